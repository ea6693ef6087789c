# The monitoring server's tests: C++ integration tests with a Beast client, the Node.js
# test with the official @foxglove/ws-protocol client, and the browser test (Chromium
# driven by playwright-core).
tipcast_add_plugin_gtest(tipcast_server_test monitor_test.cpp)
target_link_libraries(tipcast_server_test PRIVATE tipcast_server Boost::headers)
tipcast_add_plugin_gtest(tipcast_server_abuse_test abuse_test.cpp)
target_link_libraries(tipcast_server_abuse_test PRIVATE tipcast_server Boost::headers)
# The history of GET /api/history (server/src/history.cpp) and its route, without a server.
tipcast_add_plugin_gtest(tipcast_server_history_test history_test.cpp)
target_link_libraries(tipcast_server_history_test PRIVATE tipcast_server_protocol Boost::headers)
# Image channels (server/src/image_channel.cpp): the Foxglove CompressedImage schema and
# frames, decoded back (base64, PNG through core/src/png_frames) and compared pixel by pixel.
tipcast_add_gtest(tipcast_server_image_test image_channel_test.cpp)
target_link_libraries(tipcast_server_image_test PRIVATE tipcast_server_protocol Boost::headers)
# One client's backlog (server/src/client_backlog.hpp): order, bounds, what is dropped first.
tipcast_add_gtest(tipcast_server_backlog_test backlog_test.cpp)
target_include_directories(tipcast_server_backlog_test PRIVATE ${PROJECT_SOURCE_DIR}/server/src)

# Node.js and browser tests. They need Node.js and server/web/node_modules (and Chromium
# for the browser test), which scripts/install-deps.sh installs; when missing they are
# still registered and fail saying so, so that a suite without them cannot pass quietly.
set(tipcast_web_dir ${PROJECT_SOURCE_DIR}/server/web)
find_program(TIPCAST_CHROMIUM_EXECUTABLE NAMES chromium chromium-browser)
set(tipcast_node_env "TIPCAST_WEB_DIR=${tipcast_web_dir}")
if(TIPCAST_NODE_EXECUTABLE AND EXISTS ${tipcast_web_dir}/node_modules/@foxglove/ws-protocol/package.json)
  foreach(pipeline default monitor)
    if(pipeline STREQUAL "default")
      set(file ${PROJECT_SOURCE_DIR}/pipelines/default.yaml)
    else()
      set(file ${CMAKE_CURRENT_SOURCE_DIR}/pipelines/monitor.yaml)
    endif()
    add_test(NAME server_node_foxglove_client_${pipeline}
      COMMAND ${TIPCAST_NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/node/foxglove_client_test.mjs
              ${PROJECT_BINARY_DIR}/bin/tipcast ${file})
    set_tests_properties(server_node_foxglove_client_${pipeline} PROPERTIES
      ENVIRONMENT "${tipcast_node_env}" TIMEOUT 60 PASS_REGULAR_EXPRESSION "PASS")
  endforeach()
  # Several official clients on 10 s of realtime default.yaml: no seq gap for those that
  # read, drops counted for one that stops reading (issue 17).
  add_test(NAME server_node_multi_client
    COMMAND ${TIPCAST_NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/node/multi_client_test.mjs
            ${PROJECT_BINARY_DIR}/bin/tipcast ${PROJECT_SOURCE_DIR}/pipelines/default.yaml)
  # Alone: its six clients and the realtime run take most of a 2-core machine, and a client
  # starved by another test would be "too slow" for real.
  set_tests_properties(server_node_multi_client PROPERTIES
    ENVIRONMENT "${tipcast_node_env}" TIMEOUT 60 PASS_REGULAR_EXPRESSION "PASS" RUN_SERIAL TRUE)
else()
  add_test(NAME server_node_foxglove_client_default
    COMMAND ${CMAKE_COMMAND} -E echo "Node.js or server/web/node_modules missing: run scripts/install-deps.sh")
  set_tests_properties(server_node_foxglove_client_default PROPERTIES PASS_REGULAR_EXPRESSION "^PASS$")
  add_test(NAME server_node_multi_client
    COMMAND ${CMAKE_COMMAND} -E echo "Node.js or server/web/node_modules missing: run scripts/install-deps.sh")
  set_tests_properties(server_node_multi_client PROPERTIES PASS_REGULAR_EXPRESSION "^PASS$")
endif()
if(TIPCAST_NODE_EXECUTABLE AND TIPCAST_CHROMIUM_EXECUTABLE AND TIPCAST_WEB_BUILT
   AND EXISTS ${tipcast_web_dir}/node_modules/playwright-core/package.json)
  add_test(NAME server_browser_dashboard
    COMMAND ${TIPCAST_NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/dashboard_test.mjs
            ${PROJECT_BINARY_DIR}/bin/tipcast ${CMAKE_CURRENT_SOURCE_DIR}/pipelines/monitor.yaml
            ${TIPCAST_CHROMIUM_EXECUTABLE} ${PROJECT_BINARY_DIR}/server_dashboard.png)
  set_tests_properties(server_browser_dashboard PROPERTIES
    ENVIRONMENT "${tipcast_node_env}" TIMEOUT 150 PASS_REGULAR_EXPRESSION "PASS")
  # The dashboard opened 10 s into realtime default.yaml: history at once, no gap over 50 ms,
  # no drops, a camera frame. Alone, since it checks that nothing is dropped at full rate.
  add_test(NAME server_browser_history
    COMMAND ${TIPCAST_NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/history_test.mjs
            ${PROJECT_BINARY_DIR}/bin/tipcast ${PROJECT_SOURCE_DIR}/pipelines/default.yaml
            ${TIPCAST_CHROMIUM_EXECUTABLE} ${PROJECT_BINARY_DIR}/server_dashboard_history.png)
  set_tests_properties(server_browser_history PROPERTIES
    ENVIRONMENT "${tipcast_node_env}" TIMEOUT 150 PASS_REGULAR_EXPRESSION "PASS" RUN_SERIAL TRUE)
else()
  add_test(NAME server_browser_dashboard
    COMMAND ${CMAKE_COMMAND} -E echo "Chromium, Node.js, the dashboard bundle or playwright-core missing: run scripts/install-deps.sh")
  set_tests_properties(server_browser_dashboard PROPERTIES PASS_REGULAR_EXPRESSION "^PASS$")
  add_test(NAME server_browser_history
    COMMAND ${CMAKE_COMMAND} -E echo "Chromium, Node.js, the dashboard bundle or playwright-core missing: run scripts/install-deps.sh")
  set_tests_properties(server_browser_history PROPERTIES PASS_REGULAR_EXPRESSION "^PASS$")
endif()
# The dashboard's series store (server/web/src/envelope.mjs: buckets, history merging,
# memory bound), in Node.js without a browser.
if(TIPCAST_NODE_EXECUTABLE)
  add_test(NAME server_browser_envelope COMMAND ${TIPCAST_NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/envelope_test.mjs)
  set_tests_properties(server_browser_envelope PROPERTIES TIMEOUT 30 PASS_REGULAR_EXPRESSION "PASS")
else()
  add_test(NAME server_browser_envelope COMMAND ${CMAKE_COMMAND} -E echo "Node.js missing: run scripts/install-deps.sh")
  set_tests_properties(server_browser_envelope PROPERTIES PASS_REGULAR_EXPRESSION "^PASS$")
endif()
