# Odometry (issue 5): the wheel encoder as a static library (tests and benchmarks link it
# directly) and the `odometry` plugin exposing node kinds odometry.encoder and
# odometry.quadrature.
file(GLOB odometry_library_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tipcast_odometry_library STATIC ${odometry_library_sources})
target_include_directories(tipcast_odometry_library PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# EncoderParams describes its fields (tipcast/sdk/params.hpp) and checks them with it.
target_link_libraries(tipcast_odometry_library PUBLIC tipcast_core)
set_target_properties(tipcast_odometry_library PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB odometry_node_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*.cpp)
tipcast_add_plugin(odometry SOURCES ${odometry_node_sources} LIBRARIES tipcast_odometry_library)
