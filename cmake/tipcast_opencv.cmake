# Finds the OpenCV modules tipcast uses and provides the targets opencv_<module>.
#
# Debian's narrow packages (libopencv-core-dev, -imgproc-dev, -imgcodecs-dev,
# -videoio-dev) ship headers and libraries but not OpenCVConfig.cmake, which only the
# umbrella libopencv-dev carries. Use the config package when it is there, otherwise
# make imported targets from the headers and libraries directly.
set(_tipcast_opencv_modules core imgproc imgcodecs videoio)
find_package(OpenCV QUIET CONFIG COMPONENTS ${_tipcast_opencv_modules})
if(NOT OpenCV_FOUND)
  find_path(TIPCAST_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  foreach(module IN LISTS _tipcast_opencv_modules)
    if(NOT TARGET opencv_${module})
      find_library(TIPCAST_OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
      add_library(opencv_${module} SHARED IMPORTED GLOBAL)
      set_target_properties(opencv_${module} PROPERTIES
        IMPORTED_LOCATION ${TIPCAST_OPENCV_${module}_LIBRARY}
        INTERFACE_INCLUDE_DIRECTORIES ${TIPCAST_OPENCV_INCLUDE_DIR})
    endif()
  endforeach()
  message(STATUS "tipcast: OpenCV modules from ${TIPCAST_OPENCV_INCLUDE_DIR} (no OpenCVConfig.cmake)")
endif()
