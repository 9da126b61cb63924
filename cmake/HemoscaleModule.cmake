# hemoscale_add_module(<target> SOURCES <files...> [DEPS <targets...>] [KEEP_FP_CONTRACT])
# One library per module or coupler: it links hemoscale_core (plus the declared DEPS, which must
# not be other modules: they share data only through core seam types), compiles without fused
# multiply-add contraction, and is built only after the seam-rule check (cmake/check_includes.cmake)
# has passed on the source tree.
#
# -ffp-contract=off: bitwise results across thread counts and execution spaces. GCC may fuse a*b+c
# differently in a vectorised loop body, its scalar remainder and another instantiation of the same
# kernel (measured on membrane_sl: OpenMP vs Serial differed in the last bit without it).
# KEEP_FP_CONTRACT (fluid_lbm only, and core is not a module): measured on issue 12 with
# `hemoscale bench fluid` (1 thread, same minute, loaded machine): box 128^3 21.2 vs 22.5 MLUPS
# (0.94x with -ffp-contract=off), tube 18.2 vs 17.1 (1.06x): no measurable cost either way. But
# -ffp-contract=off changes the state hash of every tube deck (bitwise_tube, particles_tube,
# radial_tube, contact_tube, restart_*; bitwise_box keeps its hash), and the fluid is bitwise across
# threads and ranks without it (its row lists give each node one code path; tests *_threads_1_vs_2,
# *_ranks_1_vs_2). Kept off here so that the seam refactor is verified hash for hash; switching the
# fluid and core to -ffp-contract=off is a one-line change with a re-baselining of those hashes.
function(hemoscale_add_module target)
  cmake_parse_arguments(M "KEEP_FP_CONTRACT" "" "SOURCES;DEPS" ${ARGN})
  if(NOT M_SOURCES)
    message(FATAL_ERROR "hemoscale_add_module(${target}): no SOURCES")
  endif()
  add_library(${target} STATIC ${M_SOURCES})
  target_link_libraries(${target} PUBLIC hemoscale_core ${M_DEPS})
  if(NOT M_KEEP_FP_CONTRACT)
    target_compile_options(${target} PRIVATE -ffp-contract=off)
  endif()
  add_dependencies(${target} hemoscale_include_check)
  set_property(GLOBAL APPEND PROPERTY HEMOSCALE_MODULES ${target})
endfunction()

# The seam-rule check, run at every build before any module compiles (an ALL target).
if(NOT TARGET hemoscale_include_check)
  add_custom_target(hemoscale_include_check ALL
                    COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_includes.cmake
                    COMMENT "Seam rule: no module or coupler includes another's headers"
                    VERBATIM)
endif()
