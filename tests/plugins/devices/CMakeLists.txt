# Device nodes against emulated hardware: pseudo-terminal pairs (openpty) carrying an
# emulated E.1 Arduino and a serial ADC, and video files written with OpenCV.
add_library(tipcast_devices_test_support STATIC emulators.cpp devices_harness.cpp)
# The node kinds' parameter structs (plugins/devices/nodes/*_params.hpp), for params_test.
target_include_directories(tipcast_devices_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/plugins/devices/nodes)
target_link_libraries(tipcast_devices_test_support PUBLIC tipcast_core tipcast_devices_library tipcast_test_support util)

file(GLOB devices_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${devices_tests})
  get_filename_component(name ${source} NAME_WE)
  tipcast_add_gtest(devices_${name} ${source})
  target_link_libraries(devices_${name} PRIVATE tipcast_devices_test_support opencv_videoio opencv_imgproc)
endforeach()
