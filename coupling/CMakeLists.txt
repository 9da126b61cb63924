file(GLOB COUPLING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hemoscale_coupling STATIC ${COUPLING_SOURCES})
target_link_libraries(hemoscale_coupling PUBLIC hemoscale_core)
