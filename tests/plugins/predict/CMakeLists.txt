# One test executable per *_test.cpp file.
file(GLOB predict_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${predict_tests})
  get_filename_component(name ${source} NAME_WE)
  tipcast_add_plugin_gtest(predict_${name} ${source})
  target_link_libraries(predict_${name} PRIVATE tipcast_predict_library)
  # The nodes' own parameter structs (nodes/*_params.hpp), for the schema tests.
  target_include_directories(predict_${name} PRIVATE ${PROJECT_SOURCE_DIR}/plugins/predict/nodes)
endforeach()
