# One test executable per *_test.cpp file.
file(GLOB fusion_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${fusion_tests})
  get_filename_component(name ${source} NAME_WE)
  tipcast_add_plugin_gtest(fusion_${name} ${source})
  target_link_libraries(fusion_${name} PRIVATE tipcast_fusion_library)
  # The nodes' own parameter structs (nodes/*_params.hpp), for the schema tests.
  target_include_directories(fusion_${name} PRIVATE ${PROJECT_SOURCE_DIR}/plugins/fusion/nodes)
endforeach()
