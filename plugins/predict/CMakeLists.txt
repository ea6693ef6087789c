# The predict family (issue 6): the horizon computations as a static library and the
# `predict` plugin exposing the thesis's predictors.
file(GLOB predict_library_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tipcast_predict_library STATIC ${predict_library_sources})
target_include_directories(tipcast_predict_library PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipcast_predict_library PUBLIC tipcast_core tipcast_model_library tipcast_fusion_library Eigen3::Eigen)
set_target_properties(tipcast_predict_library PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB predict_node_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*.cpp)
tipcast_add_plugin(predict SOURCES ${predict_node_sources} LIBRARIES tipcast_predict_library)
