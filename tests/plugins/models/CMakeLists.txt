# One test executable per *_test.cpp file; the warnings and schema tests run pipelines
# in-process (the plugin test harness).
file(GLOB model_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${model_tests})
  get_filename_component(name ${source} NAME_WE)
  if(name STREQUAL "model_warnings_test" OR name STREQUAL "model_schema_test")
    tipcast_add_plugin_gtest(models_${name} ${source})
  else()
    tipcast_add_gtest(models_${name} ${source})
  endif()
  target_link_libraries(models_${name} PRIVATE tipcast_model_library)
endforeach()
