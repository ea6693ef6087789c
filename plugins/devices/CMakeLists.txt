# The real devices (issue 8): the rig's Arduino motor/encoder link and a serial ADC over
# Boost.Asio serial ports, cameras through OpenCV VideoCapture. The protocol code (frames,
# decoding, clock mapping, the serial link) is a static library the tests link directly;
# the `devices` plugin exposes node kinds devices.*.
# The serial decoders (ADC frames, the Arduino's lines) have no dependencies: a library of
# their own, which the serial fuzz target (tests/fuzz) links without building the rest.
set(devices_protocol_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/adc_frame.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/arduino_protocol.cpp)
add_library(tipcast_devices_protocol STATIC ${devices_protocol_sources})
target_include_directories(tipcast_devices_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_target_properties(tipcast_devices_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The line parsers trim with core's text helpers (tipcast/sdk/text.hpp).
target_link_libraries(tipcast_devices_protocol PUBLIC tipcast_core)

file(GLOB devices_library_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM devices_library_sources ${devices_protocol_sources})
add_library(tipcast_devices_library STATIC ${devices_library_sources})
target_include_directories(tipcast_devices_library PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipcast_devices_library PUBLIC tipcast_devices_protocol tipcast_core Boost::headers Threads::Threads
  opencv_core opencv_imgproc ${CMAKE_DL_LIBS})
set_target_properties(tipcast_devices_library PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB devices_node_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*.cpp)
tipcast_add_plugin(devices SOURCES ${devices_node_sources} LIBRARIES tipcast_devices_library)

# OpenCV's VideoCapture in a library of its own, beside libtipcast.so, which the camera node
# opens with dlopen on first use (tipcast/devices/video_source.hpp): videoio brings GDAL and
# ~120 libraries that no other pipeline needs into every process that loads this plugin.
add_library(tipcast_devices_videoio SHARED videoio/video_capture_source.cpp)
target_include_directories(tipcast_devices_videoio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipcast_devices_videoio PRIVATE opencv_core opencv_videoio)
set_target_properties(tipcast_devices_videoio PROPERTIES PREFIX "lib"
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY $<TARGET_FILE_DIR:tipcast_core>)
install(TARGETS tipcast_devices_videoio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
add_dependencies(tipcast_devices tipcast_devices_videoio)
