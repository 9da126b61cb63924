# Everything a driver or a test may need: core, the scheduler and every module.
add_library(hemoscale_all INTERFACE)
target_link_libraries(hemoscale_all INTERFACE hemoscale_coupling hemoscale_fluid_lbm hemoscale_core)
