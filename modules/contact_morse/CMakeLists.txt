# Morse contact (issue 8): particle-wall, particle-cell, cell-cell and cell-wall repulsion.
add_library(hemoscale_contact_morse STATIC contact_morse.cpp surface.cpp)
target_link_libraries(hemoscale_contact_morse PUBLIC hemoscale_core)
# Bitwise results across thread counts: no fused multiply-add contraction (see membrane_sl).
target_compile_options(hemoscale_contact_morse PRIVATE -ffp-contract=off)

