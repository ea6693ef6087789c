# tipcast_bench_devices: what the device nodes' threads spend per frame or line (ADC frame
# parsing with its CRC, the clock fit, quadrature decoding) and the hand-over to the node.
add_executable(tipcast_bench_devices devices_bench.cpp)
target_link_libraries(tipcast_bench_devices PRIVATE tipcast_devices_library benchmark::benchmark)
set_target_properties(tipcast_bench_devices PROPERTIES BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")
