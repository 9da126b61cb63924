# Spectrin-link RBC membranes (issue 5): meshes, WLC-POW/bending/area/volume forces, the module.
set(MEMBRANE_SL_SOURCES mesh.cpp model.cpp cells.cpp forces.cpp membrane_sl.cpp mesh_output.cpp)
add_library(hemoscale_membrane_sl STATIC ${MEMBRANE_SL_SOURCES})
target_link_libraries(hemoscale_membrane_sl PUBLIC hemoscale_core)

# Benchmark of force evaluations per second (not a test): hemoscale_bench_membrane [cells] [vertices] [evals]
add_executable(hemoscale_bench_membrane bench_membrane.cpp)
target_link_libraries(hemoscale_bench_membrane PRIVATE hemoscale_membrane_sl)
