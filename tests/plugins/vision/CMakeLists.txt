# One test executable per *_test.cpp file. The node tests compile the node sources in, to
# drive nodes directly (node_driver.hpp), and load the built plugins for the rig pipelines.
file(GLOB vision_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB vision_node_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/plugins/vision/nodes/*_node.cpp)
foreach(source ${vision_tests})
  get_filename_component(name ${source} NAME_WE)
  if(name STREQUAL "vision_nodes_test")
    tipcast_add_plugin_gtest(vision_${name} ${source} ${vision_node_sources})
    target_include_directories(vision_${name} PRIVATE ${PROJECT_SOURCE_DIR}/plugins/vision/nodes)
  else()
    tipcast_add_gtest(vision_${name} ${source})
  endif()
  target_link_libraries(vision_${name} PRIVATE tipcast_vision_library tipcast_rig_library opencv_imgproc)
endforeach()
