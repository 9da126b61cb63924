# The scheduler (the only place the order of a step is decided) and the simulation loop.
add_library(hemoscale_run STATIC scheduler.cpp simulation.cpp)
target_link_libraries(hemoscale_run PUBLIC hemoscale_core)
# Bitwise results across thread counts and builds: no fused multiply-add contraction (see membrane_sl).
target_compile_options(hemoscale_run PRIVATE -ffp-contract=off)
