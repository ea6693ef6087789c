add_library(tipcast_core SHARED
  src/time.cpp
  src/message.cpp
  src/message_codec.cpp
  src/text.cpp
  src/payload_fields.cpp
  src/param.cpp
  src/node.cpp
  src/diagnostics.cpp
  src/plugin_registry.cpp
  src/pipeline.cpp
  src/graph.cpp
  src/runtime.cpp
  src/recording.cpp
  src/summary.cpp
  src/describe_json.cpp
  src/loader.cpp
  src/sweep.cpp
  src/opencv_threads.cpp
  src/png_frames.cpp
)
add_library(tipcast::core ALIAS tipcast_core)
# The public headers are C++20: say so in the package, so a plugin project built with
# find_package(tipcast) compiles as C++20 without setting CMAKE_CXX_STANDARD itself.
target_compile_features(tipcast_core PUBLIC cxx_std_20)
target_compile_definitions(tipcast_core PRIVATE TIPCAST_INSTALL_PLUGIN_SUBDIR="${TIPCAST_PLUGIN_INSTALL_DIR}")
target_include_directories(tipcast_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tipcast_core
  PUBLIC opencv_core yaml-cpp nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PNG::PNG ${CMAKE_DL_LIBS})
set_target_properties(tipcast_core PROPERTIES OUTPUT_NAME tipcast EXPORT_NAME core
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
install(TARGETS tipcast_core EXPORT tipcastTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/tipcast DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
