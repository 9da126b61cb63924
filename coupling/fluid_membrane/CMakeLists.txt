# Fluid-membrane coupler (issue 14; eqn:fsi1, eqn:fsi2): link search on moving triangulated cells and
# the inside/outside flags. No module registered yet.
hemoscale_add_module(hemoscale_fluid_membrane SOURCES link_search.cpp)
