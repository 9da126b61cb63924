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
    target_link_libraries(${name} PRIVATE hemoscale_test_main hemoscale_all ${T_LIBS})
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
  set_tests_properties(${test_name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
    PROCESSORS ${T_THREADS}
    ENVIRONMENT "OMP_NUM_THREADS=${T_THREADS};OMP_PROC_BIND=spread;OMP_PLACES=threads;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;ASAN_OPTIONS=detect_leaks=0")
endfunction()

foreach(tier unit verification)
  file(GLOB_RECURSE tier_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${tier}/test_*.cpp)
  foreach(src ${tier_sources})
    get_filename_component(base ${src} NAME_WE)
    hemoscale_add_test(${base} SOURCES ${src} LABELS ${tier})
  endforeach()
endforeach()

include(${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake OPTIONAL)
