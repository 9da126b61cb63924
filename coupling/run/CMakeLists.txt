# The scheduler (the only place the order of a step is decided) and the simulation loop.
hemoscale_add_module(hemoscale_run SOURCES scheduler.cpp simulation.cpp)
