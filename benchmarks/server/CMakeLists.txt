# tipcast_bench_server: fan-out latency of the monitoring server (publication in the
# pipeline to receipt by loopback clients) and the pipeline's realtime lateness with and
# without clients.
add_executable(tipcast_bench_server fanout_bench.cpp)
target_link_libraries(tipcast_bench_server PRIVATE tipcast_core tipcast_server Boost::headers benchmark::benchmark Threads::Threads)
target_compile_definitions(tipcast_bench_server PRIVATE TIPCAST_PLUGIN_DIR="${TIPCAST_PLUGIN_OUTPUT_DIR}")
set_target_properties(tipcast_bench_server PROPERTIES BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")
add_dependencies(tipcast_bench_server tipcast_plugins)
