# The monitoring server (Boost.Asio/Beast, Foxglove WebSocket protocol) and its dashboard.
#
# The dashboard in web/ is bundled with esbuild from the npm packages that
# scripts/install-deps.sh installs (web/node_modules), then embedded into the library, so
# the tipcast binary serves it with no files beside it. Without Node.js or the npm
# packages the server still builds and serves a page saying how to get the dashboard.
set(TIPCAST_WEB_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(TIPCAST_WEB_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/web)
find_program(TIPCAST_NODE_EXECUTABLE NAMES node nodejs)
if(TIPCAST_NODE_EXECUTABLE AND EXISTS ${TIPCAST_WEB_SOURCE_DIR}/node_modules/esbuild/package.json)
  file(GLOB tipcast_web_sources CONFIGURE_DEPENDS ${TIPCAST_WEB_SOURCE_DIR}/src/*)
  set(tipcast_web_files ${TIPCAST_WEB_OUT_DIR}/index.html ${TIPCAST_WEB_OUT_DIR}/app.js ${TIPCAST_WEB_OUT_DIR}/app.css)
  add_custom_command(OUTPUT ${tipcast_web_files}
    COMMAND ${TIPCAST_NODE_EXECUTABLE} ${TIPCAST_WEB_SOURCE_DIR}/build.mjs ${TIPCAST_WEB_OUT_DIR}
    DEPENDS ${tipcast_web_sources} ${TIPCAST_WEB_SOURCE_DIR}/build.mjs ${TIPCAST_WEB_SOURCE_DIR}/package-lock.json
    WORKING_DIRECTORY ${TIPCAST_WEB_SOURCE_DIR}
    COMMENT "Bundling the monitoring dashboard with esbuild")
  set(TIPCAST_WEB_BUILT ON PARENT_SCOPE)
else()
  message(WARNING "tipcast: Node.js or server/web/node_modules missing (run scripts/install-deps.sh): "
                  "the server will serve a placeholder page instead of the dashboard")
  set(tipcast_web_files ${TIPCAST_WEB_OUT_DIR}/index.html)
  configure_file(${TIPCAST_WEB_SOURCE_DIR}/not_built.html ${TIPCAST_WEB_OUT_DIR}/index.html COPYONLY)
  set(TIPCAST_WEB_BUILT OFF PARENT_SCOPE)
endif()
set(TIPCAST_NODE_EXECUTABLE ${TIPCAST_NODE_EXECUTABLE} PARENT_SCOPE)

string(REPLACE ";" "|" tipcast_web_file_arg "${tipcast_web_files}")
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp -DFILES=${tipcast_web_file_arg}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  DEPENDS ${tipcast_web_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  COMMENT "Embedding the dashboard" VERBATIM)

# The Foxglove message parsing and the HTTP routing (with the embedded dashboard) apart from
# the server itself: the fuzz targets (tests/fuzz) need only these, and monitor_server.cpp
# is the slowest source of the tree to compile under ASan.
add_library(tipcast_server_protocol STATIC src/protocol.cpp src/http_routes.cpp src/image_channel.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
# core/src for png_frames.hpp, the PNG encoder of image channels: a private header of
# libtipcast whose functions the shared library exports (default visibility).
target_include_directories(tipcast_server_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(tipcast_server_protocol PUBLIC tipcast_core Boost::headers)
# The per-topic history of GET /api/history (server/src/history.hpp).
target_sources(tipcast_server_protocol PRIVATE src/history.cpp)

add_library(tipcast_server STATIC src/monitor_server.cpp)
target_include_directories(tipcast_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tipcast_server PUBLIC tipcast_core tipcast_server_protocol
  PRIVATE Boost::headers Threads::Threads spdlog::spdlog)
