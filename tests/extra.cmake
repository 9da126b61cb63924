# Tests that run the driver: bitwise reproducibility across thread counts, the generated deck reference.
set(compare ${CMAKE_CURRENT_SOURCE_DIR}/scripts/compare_runs.sh)
foreach(scene bitwise_tube bitwise_box)
  add_test(NAME ${scene}_threads_1_vs_2
           COMMAND ${compare} $<TARGET_FILE:hemoscale> ${CMAKE_CURRENT_SOURCE_DIR}/decks/${scene}.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/out/${scene} "--threads 1" "--threads 2")
  set_tests_properties(${scene}_threads_1_vs_2 PROPERTIES LABELS "verification" PROCESSORS 2
    ENVIRONMENT "OMP_PROC_BIND=spread;OMP_PLACES=threads;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;ASAN_OPTIONS=detect_leaks=0")
endforeach()

# docs/parameters.md must be what `hemoscale deck-reference` prints (regenerate it when this fails).
add_test(NAME deck_reference_is_current
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:hemoscale> -DDOC=${PROJECT_SOURCE_DIR}/docs/parameters.md
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_reference.cmake)
set_tests_properties(deck_reference_is_current PROPERTIES LABELS "unit"
  ENVIRONMENT "OMP_PROC_BIND=spread;OMP_PLACES=threads;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;ASAN_OPTIONS=detect_leaks=0")
