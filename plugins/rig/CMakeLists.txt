# The simulated test rig (issue 4): the truth dynamics of the mobile flexible-link
# manipulator as a static library (tests and benchmarks link it directly) and the `rig`
# plugin exposing node kind `rig.mflm`.
file(GLOB rig_library_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tipcast_rig_library STATIC ${rig_library_sources})
target_include_directories(tipcast_rig_library PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# imgproc renders the webcam's and the camera's frames (it used to arrive unnamed, through imgcodecs).
# tipcast_model_library: the drive cycle the predictors know too (models/drive_cycle.hpp).
target_link_libraries(tipcast_rig_library PUBLIC tipcast_core tipcast_model_library Eigen3::Eigen yaml-cpp opencv_imgproc)
set_target_properties(tipcast_rig_library PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB rig_node_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*.cpp)
tipcast_add_plugin(rig SOURCES ${rig_node_sources} LIBRARIES tipcast_rig_library)
