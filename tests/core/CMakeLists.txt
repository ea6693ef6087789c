# Unit tests of the runtime foundation (core/): one executable per header.
#
# coretest_nodes.cpp is a test-only plugin (kinds coretest.*: exact bursts, NaN, slow
# nodes). It lands in build/tests/core_fixtures/, never in build/lib/tipcast/, so the
# binary and `tipcast plugins` never see it.
add_library(tipcast_coretest_nodes MODULE coretest_nodes.cpp)
target_link_libraries(tipcast_coretest_nodes PRIVATE tipcast_core)
set_target_properties(tipcast_coretest_nodes PROPERTIES PREFIX "lib"
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/core_fixtures
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")

foreach(name time message_codec param pipeline graph runtime recording sweep plugin_registry summary
    opencv_threads text payload_fields)
  tipcast_add_gtest(core_${name}_test ${name}_test.cpp)
  target_include_directories(core_${name}_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(core_${name}_test PRIVATE
    TIPCAST_CORETEST_PLUGIN="$<TARGET_FILE:tipcast_coretest_nodes>")
  add_dependencies(core_${name}_test tipcast_coretest_nodes)
endforeach()
# Image frames are written and read back with OpenCV's codecs.
target_link_libraries(core_recording_test PRIVATE opencv_imgcodecs)
