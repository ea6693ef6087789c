# The monitoring server (Boost.Asio/Beast, Foxglove WebSocket protocol) is filled in by
# the remote-monitoring issue; this placeholder keeps the CLI's interface to it stable.
add_library(tipcast_server STATIC src/monitor_placeholder.cpp)
target_include_directories(tipcast_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipcast_server PUBLIC tipcast_core)
