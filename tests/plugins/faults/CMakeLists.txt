# The faults plugin: its nodes fed by test.sequence (exact counts, determinism), and the
# fault-injection pipelines of pipelines/faults/ run by the binary with their pass criteria.
file(GLOB faults_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${faults_tests})
  get_filename_component(name ${source} NAME_WE)
  tipcast_add_plugin_gtest(faults_${name} ${source})
endforeach()
