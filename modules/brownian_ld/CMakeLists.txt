# Langevin-dynamics point particles (issue 6): overdamped and exact Ornstein-Uhlenbeck integrators,
# counter-based (Philox) noise, seeding, HDF5 + XDMF output, checkpoints.
hemoscale_add_module(hemoscale_brownian_ld SOURCES brownian_ld.cpp placement.cpp ahlrichs_dunweg.cpp particle_exchange.cpp particle_output.cpp)
