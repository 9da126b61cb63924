# Fluid-membrane coupler (issue 14; eqn:fsi1, eqn:fsi2): link search on moving triangulated cells and
# the inside/outside flags. No module registered yet.
add_library(hemoscale_fluid_membrane STATIC link_search.cpp)
target_link_libraries(hemoscale_fluid_membrane PUBLIC hemoscale_core)
# Bitwise results across thread counts and builds: no fused multiply-add contraction (see membrane_sl).
target_compile_options(hemoscale_fluid_membrane PRIVATE -ffp-contract=off)
