# Integration tests that drive the tipcast binary (docs/cli.md, docs/pipeline-file.md, docs/recording-format.md): broken
# pipeline files, command-line manners, run summaries, determinism, recording and replay,
# error policies and sweeps. Every test suite is named Cli*, so `ctest -R Cli` runs them.
tipcast_add_gtest(tipcast_cli_tests
  broken_pipelines_test.cpp
  manners_test.cpp
  run_test.cpp
  recording_test.cpp
  sweep_test.cpp
  faults_test.cpp
  signals_test.cpp
  forever_test.cpp)
# The image round trip writes its source frames with OpenCV.
target_link_libraries(tipcast_cli_tests PRIVATE opencv_core opencv_imgcodecs)
# Fault injection (faults_test.cpp) runs the binary with the test-only coretest plugin.
target_compile_definitions(tipcast_cli_tests PRIVATE TIPCAST_CORETEST_PLUGIN="$<TARGET_FILE:tipcast_coretest_nodes>")
add_dependencies(tipcast_cli_tests tipcast_coretest_nodes)
# Signals (signals_test.cpp): a test-only plugin whose library starts threads with every
# signal unblocked when it is loaded, as OpenBLAS does. Never in build/lib/tipcast/.
add_library(tipcast_signal_thread_plugin MODULE signal_thread_plugin.cpp)
target_link_libraries(tipcast_signal_thread_plugin PRIVATE tipcast_core Threads::Threads)
set_target_properties(tipcast_signal_thread_plugin PROPERTIES PREFIX "lib"
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/cli_fixtures
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")
target_compile_definitions(tipcast_cli_tests PRIVATE
  TIPCAST_SIGNAL_THREAD_PLUGIN="$<TARGET_FILE:tipcast_signal_thread_plugin>")
add_dependencies(tipcast_cli_tests tipcast_signal_thread_plugin)
# The README and docs/ against the binary (readme_test.cpp): a target of its own, so that
# changing the documentation's test does not rebuild the other CLI tests.
tipcast_add_gtest(tipcast_cli_readme_tests readme_test.cpp)
# `tipcast identify rig` on recordings of rig variants (identify_rig_test.cpp): the truth is
# computed from the rig's own parameters and beam model, so it links the rig library.
tipcast_add_gtest(tipcast_cli_identify_rig_tests identify_rig_test.cpp)
target_link_libraries(tipcast_cli_identify_rig_tests PRIVATE tipcast_rig_library tipcast_model_library yaml-cpp)
# The identification loop on two rig variants outside the robustness sets (identify_loop_test.cpp):
# scripts/robustness-identified.sh end to end, the truth from the rig's own parameters and beam model.
tipcast_add_gtest(tipcast_cli_identify_loop_tests identify_loop_test.cpp)
target_link_libraries(tipcast_cli_identify_loop_tests PRIVATE tipcast_rig_library tipcast_model_library yaml-cpp)
