# tipcast_bench_vision: per-frame cost of the tip-LED tracker (full-frame search, 100 x 20
# window tracking) and of the ceiling-marker finder, one core.
add_executable(tipcast_bench_vision vision_bench.cpp)
target_link_libraries(tipcast_bench_vision PRIVATE tipcast_vision_library tipcast_rig_library benchmark::benchmark)
set_target_properties(tipcast_bench_vision PROPERTIES BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")
