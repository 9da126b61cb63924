# coupling/: the run machinery (run/: scheduler, simulation loop) and the couplers, one folder each.
add_subdirectory(run)
add_subdirectory(particle_fluid)
add_subdirectory(fluid_membrane)
