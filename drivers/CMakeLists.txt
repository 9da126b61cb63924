# Everything a driver or a test may need: core, the scheduler and every module, and register_all().
add_library(hemoscale_registry STATIC register_all.cpp)
target_link_libraries(hemoscale_registry PUBLIC hemoscale_run hemoscale_particle_fluid hemoscale_fluid_membrane hemoscale_fluid_lbm hemoscale_membrane_sl hemoscale_brownian_ld hemoscale_radial_analysis hemoscale_contact_morse hemoscale_core)
add_library(hemoscale_all INTERFACE)
target_link_libraries(hemoscale_all INTERFACE hemoscale_registry)

add_executable(hemoscale hemoscale.cpp bench.cpp bench_particles.cpp analyze.cpp)
target_link_libraries(hemoscale PRIVATE hemoscale_all)
