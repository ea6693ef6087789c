# The fusion family (issue 6): the Kalman filters as a static library (tests and benchmarks
# link it directly) and the `fusion` plugin exposing fusion.ekf and fusion.kf.
file(GLOB fusion_library_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tipcast_fusion_library STATIC ${fusion_library_sources})
target_include_directories(tipcast_fusion_library PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipcast_fusion_library PUBLIC tipcast_core Eigen3::Eigen)
set_target_properties(tipcast_fusion_library PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB fusion_node_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*.cpp)
tipcast_add_plugin(fusion SOURCES ${fusion_node_sources} LIBRARIES tipcast_fusion_library tipcast_model_library)
