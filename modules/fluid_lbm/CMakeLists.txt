file(GLOB FLUID_LBM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hemoscale_fluid_lbm STATIC ${FLUID_LBM_SOURCES})
target_link_libraries(hemoscale_fluid_lbm PUBLIC hemoscale_core)
