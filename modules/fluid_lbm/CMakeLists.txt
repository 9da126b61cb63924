file(GLOB FLUID_LBM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hemoscale_fluid_lbm STATIC ${FLUID_LBM_SOURCES})
target_link_libraries(hemoscale_fluid_lbm PUBLIC hemoscale_core)
# GCC 12 treats this CPU as znver3 and prefers 128-bit vectors; the collision is compute-heavy
# enough that 256-bit vectors pay (docs/performance.md).
if(HEMOSCALE_NATIVE AND NOT HEMOSCALE_SANITIZE)
  target_compile_options(hemoscale_fluid_lbm PRIVATE -mprefer-vector-width=512)
endif()
