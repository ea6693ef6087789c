tipcast_add_plugin_gtest(plugin_eval_test score_test.cpp)
# A test-only plugin (evaltest.predictions: predictions with chosen variances), in a
# test-only directory, never in build/lib/tipcast/.
add_library(tipcast_evaltest_nodes MODULE prediction_rows.cpp)
target_link_libraries(tipcast_evaltest_nodes PRIVATE tipcast_core)
set_target_properties(tipcast_evaltest_nodes PROPERTIES PREFIX "lib"
  LIBRARY_OUTPUT_DIRECTORY ${TIPCAST_TEST_FIXTURE_DIR}/evaltest
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")
target_compile_definitions(plugin_eval_test PRIVATE TIPCAST_EVALTEST_PLUGIN="$<TARGET_FILE:tipcast_evaltest_nodes>"
  TIPCAST_TESTNODES_PLUGIN_FOR_EVAL="$<TARGET_FILE:tipcast_testnodes>")
add_dependencies(plugin_eval_test tipcast_evaltest_nodes)
