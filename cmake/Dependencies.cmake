# Third-party packages. Kokkos: 3.4 <= version < 4.0 (tested: 3.4.1 built by tools/setup.sh).
find_package(Kokkos 3.4 REQUIRED)
if(Kokkos_VERSION VERSION_GREATER_EQUAL 4.0)
  message(FATAL_ERROR "hemoscale supports Kokkos 3.4 to 3.7 (found ${Kokkos_VERSION} at ${Kokkos_DIR}); "
                      "Kokkos 4 changed the API. Unset Kokkos_ROOT to use the Kokkos 3.4.1 that tools/setup.sh builds.")
endif()
if(NOT "OPENMP" IN_LIST Kokkos_DEVICES)
  if(HEMOSCALE_ALLOW_SERIAL)
    message(WARNING "Kokkos at ${Kokkos_DIR} has no OpenMP backend (devices: ${Kokkos_DEVICES}); "
                    "building Serial-only because HEMOSCALE_ALLOW_SERIAL=ON: every kernel runs on one thread.")
  else()
    message(FATAL_ERROR "Kokkos at ${Kokkos_DIR} has no OpenMP backend (devices: ${Kokkos_DEVICES}). "
                        "Debian's libtrilinos-kokkos-dev is Serial-only. Either let tools/setup.sh build Kokkos "
                        "3.4.1 with OpenMP (unset Kokkos_ROOT), point Kokkos_ROOT at a Kokkos "
                        "built with -DKokkos_ENABLE_OPENMP=ON, or ask for Serial with -DHEMOSCALE_ALLOW_SERIAL=ON.")
  endif()
endif()
message(STATUS "Kokkos ${Kokkos_VERSION} at ${Kokkos_DIR}, devices: ${Kokkos_DEVICES}")

find_package(MPI REQUIRED COMPONENTS C CXX)
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "HDF5 at ${HDF5_INCLUDE_DIRS} is not parallel; install libhdf5-openmpi-dev")
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
if(HEMOSCALE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(benchmark QUIET)
endif()

add_library(hemoscale_deps INTERFACE)
target_link_libraries(hemoscale_deps INTERFACE Kokkos::kokkos MPI::MPI_CXX ${HDF5_C_LIBRARIES} Eigen3::Eigen yaml-cpp)
target_include_directories(hemoscale_deps SYSTEM INTERFACE ${HDF5_C_INCLUDE_DIRS} ${RANDOM123_INCLUDE_DIR} ${CLI11_INCLUDE_DIR})
target_compile_definitions(hemoscale_deps INTERFACE ${HDF5_C_DEFINITIONS})
