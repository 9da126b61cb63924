# Morse contact (issue 8): particle-wall, particle-cell, cell-cell and cell-wall repulsion.
hemoscale_add_module(hemoscale_contact_morse SOURCES contact_morse.cpp surface.cpp)

# Not a test: contact evaluations per second and the long hard case (docs/contact.md).
add_executable(hemoscale_bench_contact bench_contact.cpp)
target_link_libraries(hemoscale_bench_contact PRIVATE hemoscale_registry)
