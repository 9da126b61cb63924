file(GLOB FLUID_LBM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# KEEP_FP_CONTRACT: measured and reasoned in cmake/HemoscaleModule.cmake.
hemoscale_add_module(hemoscale_fluid_lbm SOURCES ${FLUID_LBM_SOURCES} KEEP_FP_CONTRACT)
# GCC 12 treats this CPU as znver3 and prefers 128-bit vectors; the collision is compute-heavy
# enough that 256-bit vectors pay (docs/performance.md).
if(HEMOSCALE_NATIVE AND NOT HEMOSCALE_SANITIZE)
  target_compile_options(hemoscale_fluid_lbm PRIVATE -mprefer-vector-width=512)
endif()
