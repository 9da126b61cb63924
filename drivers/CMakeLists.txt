# Everything a driver or a test may need: core, the scheduler and every module, and register_all().
add_library(hemoscale_registry STATIC register_all.cpp)
target_link_libraries(hemoscale_registry PUBLIC hemoscale_run hemoscale_particle_fluid hemoscale_fluid_membrane hemoscale_fluid_lbm hemoscale_membrane_sl hemoscale_brownian_ld hemoscale_radial_analysis hemoscale_contact_morse hemoscale_core)
# Experiment runners that drive a module the way a laboratory would (the optical tweezers of Mills
# 2004), for the studies below and the verification tests; not part of any module.
add_library(hemoscale_experiments STATIC experiments/stretching.cpp)
target_link_libraries(hemoscale_experiments PUBLIC hemoscale_membrane_sl hemoscale_core)
target_compile_options(hemoscale_experiments PRIVATE -ffp-contract=off)

# The pack stage of the tube scene builder (docs/scenes.md): a scene composition (membrane + contact).
add_library(hemoscale_pack STATIC pack.cpp)
target_link_libraries(hemoscale_pack PUBLIC hemoscale_run hemoscale_membrane_sl hemoscale_core)
target_compile_options(hemoscale_pack PRIVATE -ffp-contract=off)

add_library(hemoscale_all INTERFACE)
target_link_libraries(hemoscale_all INTERFACE hemoscale_registry hemoscale_experiments hemoscale_pack)

add_executable(hemoscale hemoscale.cpp bench.cpp bench_particles.cpp bench_membrane.cpp bench_contact.cpp bench_cells.cpp analyze.cpp
               mpi_bytes.cpp)
target_link_libraries(hemoscale PRIVATE hemoscale_all)

# Studies (not tests): the mesh-resolution and relaxed-shape studies of docs/membrane.md.
add_executable(hemoscale_membrane_resolution studies/membrane_resolution.cpp)
target_link_libraries(hemoscale_membrane_resolution PRIVATE hemoscale_experiments hemoscale_run)
add_executable(hemoscale_membrane_shape studies/membrane_shape.cpp)
target_link_libraries(hemoscale_membrane_shape PRIVATE hemoscale_membrane_sl hemoscale_run)
