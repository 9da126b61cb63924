# Spectrin-link RBC membranes (issue 5): meshes, WLC-POW/bending/area/volume forces, the module.
set(MEMBRANE_SL_SOURCES mesh_generate.cpp mesh_topology.cpp mesh_metrics.cpp mesh_io.cpp model.cpp cells.cpp forces.cpp membrane_sl.cpp mesh_output.cpp)
add_library(hemoscale_membrane_sl STATIC ${MEMBRANE_SL_SOURCES})
target_link_libraries(hemoscale_membrane_sl PUBLIC hemoscale_core)
# Bitwise results across thread counts and execution spaces: no fused multiply-add contraction,
# whose use can differ between a vectorised loop body, its scalar remainder and another
# instantiation of the same kernel (measured: OpenMP vs Serial differed in the last bit without it).
target_compile_options(hemoscale_membrane_sl PRIVATE -ffp-contract=off)

