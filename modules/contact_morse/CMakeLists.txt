# Morse contact (issue 8): particle-wall, particle-cell, cell-cell and cell-wall repulsion.
hemoscale_add_module(hemoscale_contact_morse SOURCES contact_morse.cpp surface.cpp)

