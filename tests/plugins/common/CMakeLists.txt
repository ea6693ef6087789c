# Shared by the plugin tests: a test-only plugin (kind test.sequence: publishes exactly the
# messages a test asks for) and a harness that runs YAML pipelines through a Runtime.
#
# The fixture plugin lands in a test-only directory, never in build/lib/tipcast/, so that
# the binary and `tipcast plugins` never see it.
set(TIPCAST_TEST_FIXTURE_DIR ${PROJECT_BINARY_DIR}/tests/plugin_fixtures CACHE INTERNAL
    "test-only plugin libraries (not on the default search path)")

add_library(tipcast_testnodes MODULE test_nodes.cpp)
target_link_libraries(tipcast_testnodes PRIVATE tipcast_core)
set_target_properties(tipcast_testnodes PROPERTIES PREFIX "lib"
  LIBRARY_OUTPUT_DIRECTORY ${TIPCAST_TEST_FIXTURE_DIR}/testnodes
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")

add_library(tipcast_plugin_test_harness STATIC harness.cpp)
target_include_directories(tipcast_plugin_test_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tipcast_plugin_test_harness PUBLIC tipcast_core tipcast_test_support)
target_compile_definitions(tipcast_plugin_test_harness PRIVATE
  TIPCAST_TESTNODES_PLUGIN="$<TARGET_FILE:tipcast_testnodes>")
add_dependencies(tipcast_plugin_test_harness tipcast_testnodes)

# tipcast_add_plugin_gtest(NAME SOURCES...): a tipcast_add_gtest that also gets the harness.
function(tipcast_add_plugin_gtest name)
  tipcast_add_gtest(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE tipcast_plugin_test_harness)
  add_dependencies(${name} tipcast_testnodes)
endfunction()

# Every kind's parameter schema comes from described structs (issue 18), for all plugins.
tipcast_add_plugin_gtest(plugin_param_schema_test param_schema_test.cpp)
