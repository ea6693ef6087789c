# tipcast_bench: the runtime's and the rig's benchmarks. Each plugin family may add its own
# benchmark executable in benchmarks/<family>/ (tipcast_bench_<family>), so families land
# their benchmarks without editing this file.
add_executable(tipcast_bench message_hop_bench.cpp alloc_counter.cpp rig_bench.cpp)
target_link_libraries(tipcast_bench PRIVATE tipcast_core tipcast_rig_library benchmark::benchmark)
target_compile_definitions(tipcast_bench PRIVATE TIPCAST_PLUGIN_DIR="${TIPCAST_PLUGIN_OUTPUT_DIR}")
set_target_properties(tipcast_bench PROPERTIES BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")

foreach(family signal vision odometry fusion predict devices server)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${family}/CMakeLists.txt)
    add_subdirectory(${family})
  endif()
endforeach()
