# Spectrin-link RBC membranes (issue 5): meshes, WLC-POW/bending/area/volume forces, the module.
set(MEMBRANE_SL_SOURCES mesh.cpp model.cpp cells.cpp forces.cpp membrane_sl.cpp mesh_output.cpp stretching.cpp)
add_library(hemoscale_membrane_sl STATIC ${MEMBRANE_SL_SOURCES})
target_link_libraries(hemoscale_membrane_sl PUBLIC hemoscale_core)
# Bitwise results across thread counts and execution spaces: no fused multiply-add contraction,
# whose use can differ between a vectorised loop body, its scalar remainder and another
# instantiation of the same kernel (measured: OpenMP vs Serial differed in the last bit without it).
target_compile_options(hemoscale_membrane_sl PRIVATE -ffp-contract=off)

# Not tests: the force benchmark and the mesh-resolution study (docs/membrane.md).
add_executable(hemoscale_bench_membrane bench_membrane.cpp)
target_link_libraries(hemoscale_bench_membrane PRIVATE hemoscale_membrane_sl)
add_executable(hemoscale_membrane_resolution study_resolution.cpp)
target_link_libraries(hemoscale_membrane_resolution PRIVATE hemoscale_membrane_sl hemoscale_run)
add_executable(hemoscale_membrane_shape study_shape.cpp)
target_link_libraries(hemoscale_membrane_shape PRIVATE hemoscale_membrane_sl hemoscale_run)
