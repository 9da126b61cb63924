# Fluid-particle coupler (eqn:fsi3, eqn:fsi4): trilinear interpolation and spreading.
add_library(hemoscale_particle_fluid STATIC particle_fluid.cpp)
target_link_libraries(hemoscale_particle_fluid PUBLIC hemoscale_core)
# Bitwise results across thread counts and builds: no fused multiply-add contraction (see membrane_sl).
target_compile_options(hemoscale_particle_fluid PRIVATE -ffp-contract=off)
