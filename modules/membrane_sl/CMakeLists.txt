# Spectrin-link RBC membranes (issue 5): meshes, WLC-POW/bending/area/volume forces, the module.
set(MEMBRANE_SL_SOURCES mesh_generate.cpp mesh_topology.cpp mesh_metrics.cpp mesh_io.cpp model.cpp cells.cpp forces.cpp membrane_sl.cpp membrane_schema.cpp stability.cpp membrane_io.cpp mesh_output.cpp packing.cpp)
# (-ffp-contract=off and why: cmake/HemoscaleModule.cmake.)
hemoscale_add_module(hemoscale_membrane_sl SOURCES ${MEMBRANE_SL_SOURCES})

# forces.cpp: -fno-math-errno lets the force kernel's sqrt become a SIMD instruction (with errno
# the compiler keeps a scalar call per element); results are unchanged (sqrt is correctly rounded
# either way), only errno is no longer set. Measured with `hemoscale bench membrane` (docs/membrane.md).
set_source_files_properties(forces.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
