# Sensor conditioning (issue 5, plugins/signal): the filters, integrators, walking-bias
# remover, accelerometer calibration and delay estimator as a static library (tests,
# benchmarks and `tipcast identify accel` link it) and the `signal` plugin exposing them as
# node kinds signal.*.
file(GLOB signal_library_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tipcast_signal_library STATIC ${signal_library_sources})
target_include_directories(tipcast_signal_library PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipcast_signal_library PUBLIC tipcast_core Eigen3::Eigen)
set_target_properties(tipcast_signal_library PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB signal_node_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*.cpp)
tipcast_add_plugin(signal SOURCES ${signal_node_sources} LIBRARIES tipcast_signal_library)
