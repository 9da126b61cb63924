# Fluid-membrane coupler (issue 14; eqn:fsi1, eqn:fsi2): link search on moving triangulated cells,
# inside/outside flags, and the coupler module (method ald | ibm).
hemoscale_add_module(hemoscale_fluid_membrane SOURCES link_search.cpp inside_flags.cpp fluid_membrane.cpp)
