# Test binaries: every tests/unit/**/test_*.cpp and tests/verification/**/test_*.cpp is one binary,
# registered with CTest under its directory's label. Options per test: see hemoscale_add_test.
add_library(hemoscale_test_main STATIC harness/main.cpp)
target_link_libraries(hemoscale_test_main PUBLIC hemoscale_core GTest::gtest)
# Shared test scenes and folders (tests/support/): one place instead of a copy per test.
add_library(hemoscale_test_support STATIC support/scene.cpp)
target_link_libraries(hemoscale_test_support PUBLIC hemoscale_all)
target_link_libraries(hemoscale_test_main PUBLIC hemoscale_test_support)
set(HEMOSCALE_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

# hemoscale_add_test(<name> SOURCES <files> LABELS <labels> [LIBS <libs>] [THREADS n] [RANKS n] [TIMEOUT s])
function(hemoscale_add_test name)
  cmake_parse_arguments(T "" "THREADS;RANKS;TIMEOUT" "SOURCES;LABELS;LIBS;ARGS" ${ARGN})
  if(NOT TARGET ${name})
    add_executable(${name} ${T_SOURCES})
    target_link_libraries(${name} PRIVATE hemoscale_test_main ${T_LIBS})
    target_compile_definitions(${name} PRIVATE HEMOSCALE_TEST_DATA="${HEMOSCALE_TEST_DATA}"
                               HEMOSCALE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
  if(NOT T_THREADS)
    set(T_THREADS 2)
  endif()
  if(NOT T_RANKS)
    set(T_RANKS 1)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set(test_name ${name})
  if(T_RANKS GREATER 1)
    set(test_name ${name}_np${T_RANKS})
    add_test(NAME ${test_name} COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${T_RANKS} --oversubscribe
             ${MPIEXEC_PREFLAGS} $<TARGET_FILE:${name}> ${T_ARGS} ${MPIEXEC_POSTFLAGS})
    list(APPEND T_LABELS mpi)
  else()
    add_test(NAME ${test_name} COMMAND $<TARGET_FILE:${name}> ${T_ARGS})
  endif()
  # Threads bound (spread) only for multi-thread tests, which have the machine to themselves
  # (PROCESSORS): a bound single thread sits on the first core of the process's mask, so two
  # one-thread tests that ctest runs side by side shared one core and left the other idle
  # (test_rbc_shear 173 s alone, over 420 s in the suite; ninth session).
  if(T_THREADS GREATER 1 AND T_RANKS EQUAL 1)
    set(bind "OMP_PROC_BIND=spread;OMP_PLACES=threads")
  else()
    set(bind "OMP_PROC_BIND=false")
  endif()
  math(EXPR procs "${T_THREADS} * ${T_RANKS}") # every rank's threads
  set_tests_properties(${test_name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
    PROCESSORS ${procs}
    ENVIRONMENT "OMP_NUM_THREADS=${T_THREADS};${bind};OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;ASAN_OPTIONS=detect_leaks=0")
endfunction()

# Each unit test links only the library of its directory (tests/unit/fluid_lbm -> hemoscale_fluid_lbm,
# tests/unit/core -> hemoscale_core, ...), so a test cannot lean on a module it does not test. A
# test that runs whole decks (it or a header beside it includes drivers/register_all.hpp) links
# the registry; one that drives the scheduler (coupling/run/) links hemoscale_run. Verification
# tests run whole decks and link the registry.
set(HEMOSCALE_UNIT_LIBS_core hemoscale_core)
set(HEMOSCALE_UNIT_LIBS_coupling hemoscale_run)
set(HEMOSCALE_UNIT_LIBS_drivers hemoscale_all)
set(HEMOSCALE_UNIT_LIBS_fluid_membrane hemoscale_fluid_membrane)
foreach(m fluid_lbm membrane_sl brownian_ld contact_morse radial_analysis)
  set(HEMOSCALE_UNIT_LIBS_${m} hemoscale_${m})
endforeach()
function(hemoscale_test_libs src tier out)
  if(tier STREQUAL "verification")
    set(${out} hemoscale_all PARENT_SCOPE)
    return()
  endif()
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(key ${dir} NAME)
  if(NOT DEFINED HEMOSCALE_UNIT_LIBS_${key})
    message(FATAL_ERROR "tests/unit/${key}: no library declared for this test directory (tests/CMakeLists.txt)")
  endif()
  set(libs ${HEMOSCALE_UNIT_LIBS_${key}})
  file(GLOB local_headers ${dir}/*.hpp)
  set(text "")
  foreach(f ${src} ${local_headers})
    file(READ ${f} t)
    string(APPEND text "${t}")
  endforeach()
  if(text MATCHES "#include \"drivers/register_all.hpp\"")
    list(APPEND libs hemoscale_all)
  elseif(text MATCHES "#include \"coupling/run/")
    list(APPEND libs hemoscale_run)
  endif()
  set(${out} ${libs} PARENT_SCOPE)
endfunction()

foreach(tier unit verification)
  file(GLOB_RECURSE tier_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${tier}/test_*.cpp)
  foreach(src ${tier_sources})
    get_filename_component(base ${src} NAME_WE)
    hemoscale_test_libs(${src} ${tier} libs)
    hemoscale_add_test(${base} SOURCES ${src} LABELS ${tier} LIBS ${libs})
  endforeach()
endforeach()

# Six 6000-step runs of the tube cell (ALD, IBM 2- and 4-point, two tubes): ~1-2 min idle, longer
# on a loaded machine.
set_tests_properties(test_rbc_tube_methods PROPERTIES TIMEOUT 900)
# The tube scene builder's packings (docs/scenes.md): several short packings, ~30 s on 2 cores.
set_tests_properties(test_packing PROPERTIES TIMEOUT 400)

# The seam rule (cmake/check_includes.cmake): the real tree passes; a fixture tree with one stray
# include must fail, naming the file and line (negative control: the check can fail).
add_test(NAME include_check_tree
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_includes.cmake)
add_test(NAME include_check_stray_fails
         COMMAND ${CMAKE_COMMAND} -DROOT=${HEMOSCALE_TEST_DATA}/include_check/stray
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_includes.cmake)
set_tests_properties(include_check_tree PROPERTIES LABELS unit TIMEOUT 60)
# PASS_REGULAR_EXPRESSION: passes only if the output reports exactly the one stray include.
set_tests_properties(include_check_stray_fails PROPERTIES LABELS unit TIMEOUT 60
  PASS_REGULAR_EXPRESSION "\\(1 include\\(s\\)\\).*modules/a/a.cpp:3: includes \"modules/b/b.hpp\"")

# The stability suite (issue 17, `ctest -L stability`): hard cases that run their length with
# asserted invariants or are refused before the first step; whole decks, so the registry. Each case
# takes seconds; the label's total stays under ~2 min on 2 cores.
file(GLOB stability_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stability/test_*.cpp)
foreach(src ${stability_sources})
  get_filename_component(base ${src} NAME_WE)
  set(labels stability)
  if(base MATCHES "effects")
    list(APPEND labels effects)   # "only the effects a scene calls for" (ctest -L effects)
  endif()
  # One thread: the lattices and particle sets are small, and on the shared machine a 2-thread run of
  # test_stability_fluid took 94 s against 6.5 s on one (load 8-10); thread independence is tested
  # bitwise elsewhere (tests/extra.cmake).
  hemoscale_add_test(${base} SOURCES ${src} LABELS ${labels} LIBS hemoscale_all TIMEOUT 400 THREADS 1)
endforeach()
# The 45 % packed tube (pack 6500 steps, coupled run 1000 steps, control 600): ~56 s on one thread at
# load 2, 125 s on the ninth session's slower machine; the suite's timeout would not cover that
# machine shared.
set_tests_properties(test_stability_hct45 PROPERTIES TIMEOUT 600)
# The cell at the slab boundary under 2 ranks (issue 14 hard cases): the same binary, that case only.
hemoscale_add_test(test_stability_cells SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/stability/test_stability_cells.cpp
                   LABELS stability LIBS hemoscale_all TIMEOUT 400 THREADS 1 RANKS 2
                   ARGS --gtest_filter=StabilityCells.TheCapsuleAcrossTheSlabBoundaryUnderTwoRanks)

include(${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake OPTIONAL)

# The tube statistics (issue 16, docs/analysis.md): geometry on synthetic meshes (ms), two 3000-step
# plasma-only Poiseuille runs (~10 s) and a 200-step run with four cells in the 20 um tube (~25 s).
set_tests_properties(test_tube_stats PROPERTIES TIMEOUT 240)
