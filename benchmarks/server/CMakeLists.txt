# tipcast_bench_server: fan-out of the monitoring server to loopback WebSocket clients while
# pipelines/default.yaml runs in realtime (received share, latency, the pipeline's lateness
# with and without clients, server CPU per message, coalescing on and off); a plain
# executable with its own table, since a fan-out run is one long measurement, not a loop
# Google Benchmark could repeat. `tipcast_bench_server --help` lists its options.
add_executable(tipcast_bench_server fanout_bench.cpp)
target_include_directories(tipcast_bench_server PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks)
target_link_libraries(tipcast_bench_server PRIVATE tipcast_core tipcast_server Boost::headers Eigen3::Eigen
  CLI11::CLI11 spdlog::spdlog Threads::Threads)
target_compile_definitions(tipcast_bench_server PRIVATE TIPCAST_PLUGIN_DIR="${TIPCAST_PLUGIN_OUTPUT_DIR}"
  TIPCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(tipcast_bench_server PROPERTIES BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")
add_dependencies(tipcast_bench_server tipcast_plugins)

# tipcast_bench_image: the cost of one image-channel frame (PNG and base64 CompressedImage
# JSON) for the rig's own camera and webcam frames (Google Benchmark).
add_executable(tipcast_bench_image image_bench.cpp)
target_link_libraries(tipcast_bench_image PRIVATE tipcast_server_protocol tipcast_rig_library benchmark::benchmark)
set_target_properties(tipcast_bench_image PROPERTIES BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")

# The --quick slice completes and prints its table and JSON (no timing is asserted).
if(TIPCAST_BUILD_TESTS)
  add_test(NAME bench_server_fanout_quick
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:tipcast_bench_server>
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/fanout_quick.json -P ${CMAKE_CURRENT_SOURCE_DIR}/check_quick.cmake)
  set_tests_properties(bench_server_fanout_quick PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
endif()
