# hemoscale: cellular blood flow across scales (LBM fluid, spectrin-link RBCs, Langevin particles).
cmake_minimum_required(VERSION 3.20)
project(hemoscale VERSION 0.1.0 LANGUAGES C CXX)   # C: CMake's FindHDF5 test-compiles C

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HEMOSCALE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HEMOSCALE_ALLOW_SERIAL "Accept a Kokkos without the OpenMP backend (Serial only)" OFF)
option(HEMOSCALE_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
option(HEMOSCALE_BUILD_TESTS "Build the test suite" ON)

include(cmake/Dependencies.cmake)
include(cmake/HemoscaleModule.cmake)   # hemoscale_add_module() and the seam-rule check

add_compile_options(-Wall -Wextra)
if(HEMOSCALE_NATIVE AND NOT HEMOSCALE_SANITIZE)
  add_compile_options(-march=native)
endif()
if(HEMOSCALE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(core)
add_subdirectory(modules)
add_subdirectory(coupling)
add_subdirectory(drivers)
if(HEMOSCALE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
