# Radial concentration and diffusivity analyses (issue 7): a pure host library (radial_stats, the
# result files and snapshot reader) and the deck module `radial_analysis`.
hemoscale_add_module(hemoscale_radial_analysis SOURCES radial_stats.cpp radial_io.cpp radial_analysis.cpp equilibrium.cpp tube_stats.cpp)
target_compile_definitions(hemoscale_radial_analysis PRIVATE
                           HEMOSCALE_PLOT_RADIAL="${PROJECT_SOURCE_DIR}/tools/plot_radial.py")
