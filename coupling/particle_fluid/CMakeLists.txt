# Fluid-particle coupler (eqn:fsi3, eqn:fsi4): trilinear interpolation and spreading.
hemoscale_add_module(hemoscale_particle_fluid SOURCES particle_fluid.cpp)
