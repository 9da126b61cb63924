#pragma once
#include "coupling/c/c_detail.hpp"
#include "core/fields.hpp"
