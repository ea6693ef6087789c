# The thesis's analytical models (sections 3.4-3.7): a static library that predictors and
# the `tipcast identify` command link directly, and the `models` plugin exposing nodes.
file(GLOB model_library_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tipcast_model_library STATIC ${model_library_sources})
target_include_directories(tipcast_model_library PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipcast_model_library PUBLIC tipcast_core Eigen3::Eigen yaml-cpp)
target_compile_definitions(tipcast_model_library PUBLIC
  TIPCAST_MODEL_PRESET_DIR="${CMAKE_CURRENT_SOURCE_DIR}/presets"
  TIPCAST_MODEL_PRESET_INSTALL_SUBDIR="${CMAKE_INSTALL_DATADIR}/tipcast/presets")
set_target_properties(tipcast_model_library PROPERTIES POSITION_INDEPENDENT_CODE ON)
install(DIRECTORY presets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tipcast/presets)

file(GLOB model_node_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*.cpp)
if(model_node_sources)
  tipcast_add_plugin(models SOURCES ${model_node_sources} LIBRARIES tipcast_model_library)
endif()
