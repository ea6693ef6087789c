# One test executable per *_test.cpp file.
file(GLOB model_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${model_tests})
  get_filename_component(name ${source} NAME_WE)
  tipcast_add_gtest(models_${name} ${source})
  target_link_libraries(models_${name} PRIVATE tipcast_model_library)
endforeach()
