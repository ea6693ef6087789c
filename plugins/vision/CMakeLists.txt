# Vision (issue 5): the tip-LED tracker and the ceiling-marker localiser as a static library
# (tests, benchmarks and tools link it directly) and the `vision` plugin exposing node kinds
# vision.led_tracker and vision.ceiling_marker.
file(GLOB vision_library_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tipcast_vision_library STATIC ${vision_library_sources})
target_include_directories(tipcast_vision_library PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipcast_vision_library PUBLIC tipcast_core opencv_core opencv_imgproc)
set_target_properties(tipcast_vision_library PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB vision_node_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*.cpp)
tipcast_add_plugin(vision SOURCES ${vision_node_sources} LIBRARIES tipcast_vision_library)

# tools/teach_marker_table: the taught table of section 3.2.5 on the simulated webcam.
if(TARGET tipcast_rig_library)
  add_executable(tipcast_teach_marker_table tools/teach_marker_table.cpp)
  target_link_libraries(tipcast_teach_marker_table PRIVATE tipcast_vision_library tipcast_rig_library CLI11::CLI11)
  set_target_properties(tipcast_teach_marker_table PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin
    BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")
endif()
