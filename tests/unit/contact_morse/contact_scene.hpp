// hemoscale — tests/unit/contact_morse/contact_scene.hpp
// Moved to tests/support/contact_scene.hpp; this forward stays only for
// tests/verification/contact_morse/test_contact_physics.cpp's include until that file (another
// helper's) includes "tests/support/contact_scene.hpp" itself.
#pragma once
#include "tests/support/contact_scene.hpp"
