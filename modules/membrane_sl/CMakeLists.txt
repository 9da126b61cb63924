# Spectrin-link RBC membranes (issue 5): meshes, WLC-POW/bending/area/volume forces, the module.
set(MEMBRANE_SL_SOURCES mesh.cpp model.cpp cells.cpp forces.cpp membrane_sl.cpp mesh_output.cpp stretching.cpp)
# (-ffp-contract=off and why: cmake/HemoscaleModule.cmake.)
hemoscale_add_module(hemoscale_membrane_sl SOURCES ${MEMBRANE_SL_SOURCES})

# Not tests: the force benchmark and the mesh-resolution study (docs/membrane.md).
add_executable(hemoscale_bench_membrane bench_membrane.cpp)
target_link_libraries(hemoscale_bench_membrane PRIVATE hemoscale_membrane_sl)
add_executable(hemoscale_membrane_resolution study_resolution.cpp)
target_link_libraries(hemoscale_membrane_resolution PRIVATE hemoscale_membrane_sl hemoscale_run)
add_executable(hemoscale_membrane_shape study_shape.cpp)
target_link_libraries(hemoscale_membrane_shape PRIVATE hemoscale_membrane_sl hemoscale_run)
