# Langevin-dynamics point particles (issue 6): overdamped and exact Ornstein-Uhlenbeck integrators,
# counter-based (Philox) noise, seeding, HDF5 + XDMF output, checkpoints.
add_library(hemoscale_brownian_ld STATIC brownian_ld.cpp ahlrichs_dunweg.cpp particle_exchange.cpp particle_output.cpp)
target_link_libraries(hemoscale_brownian_ld PUBLIC hemoscale_core)
# Bitwise results across thread counts: no fused multiply-add contraction (see membrane_sl).
target_compile_options(hemoscale_brownian_ld PRIVATE -ffp-contract=off)
