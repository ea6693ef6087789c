# tipcast_bench_signal: per-sample cost of the signal family's filters at the accelerometer's
# 11 kHz (issue 5; thesis Table 4.1 reports MATLAB's batch times for comparison).
add_executable(tipcast_bench_signal signal_bench.cpp)
target_link_libraries(tipcast_bench_signal PRIVATE tipcast_signal_library benchmark::benchmark)
set_target_properties(tipcast_bench_signal PROPERTIES BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")
