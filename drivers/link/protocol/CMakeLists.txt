# The robot link's messages (protocol.hpp) and ARCOS framing, shared by the
# link drivers, the tests' independent decoders excepted.
add_library(rapport_link_protocol src/arcos.cpp)
target_include_directories(rapport_link_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rapport_link_protocol PUBLIC rapport_hal)
rapport_target_warnings(rapport_link_protocol)
