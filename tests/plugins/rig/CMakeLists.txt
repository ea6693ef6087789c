# One test executable per *_test.cpp file.
file(GLOB rig_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${rig_tests})
  get_filename_component(name ${source} NAME_WE)
  tipcast_add_gtest(rig_${name} ${source})
  target_link_libraries(rig_${name} PRIVATE tipcast_rig_library opencv_imgproc opencv_imgcodecs)
  # The rig nodes' shared parameter structs (TruthStreamParams, LongRangeIrParams), for rig_params_test.
  target_include_directories(rig_${name} PRIVATE ${PROJECT_SOURCE_DIR}/plugins/rig/nodes)
endforeach()
