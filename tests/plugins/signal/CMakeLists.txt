# Tests of the signal family (issue 5): one executable per *_test.cpp. The library tests
# check the filters, integrators, walking-bias remover, calibration and delay estimator
# against analytic references; the node tests run pipelines in-process (signal_harness.hpp).
file(GLOB signal_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${signal_tests})
  get_filename_component(name ${source} NAME_WE)
  tipcast_add_plugin_gtest(signal_${name} ${source})
  target_link_libraries(signal_${name} PRIVATE tipcast_signal_library tipcast_rig_library)
  target_compile_definitions(signal_${name} PRIVATE SIGNAL_TEST_TESTNODES_PLUGIN="$<TARGET_FILE:tipcast_testnodes>")
endforeach()
