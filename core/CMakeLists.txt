file(GLOB HEMOSCALE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hemoscale_core STATIC ${HEMOSCALE_CORE_SOURCES})
target_include_directories(hemoscale_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hemoscale_core PUBLIC hemoscale_deps)
# Interpolation/spreading weights and sums must round alike in every build (bitwise results).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/lattice_map.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
