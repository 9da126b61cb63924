#pragma once
#include "core/kokkos_types.hpp"
