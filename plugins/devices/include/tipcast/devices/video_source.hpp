// A camera, video file or stream through OpenCV's VideoCapture, loaded only when a
// devices.camera node first opens one.
//
// OpenCV's videoio links imgcodecs and through it GDAL with about 120 more libraries (0.8 s
// of start-up here, and a BLAS that may start threads before main). The devices plugin is
// loaded by every tipcast process (`tipcast plugins`, every run), but only a pipeline with a
// camera needs videoio: so VideoCapture lives in libtipcast_devices_videoio.so, beside
// libtipcast.so, which new_video_source() opens with dlopen on first use.
//
// The methods mirror cv::VideoCapture's (properties are its cv::CAP_PROP_* numbers).
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace tipcast::devices {

class VideoSource {
 public:
  virtual ~VideoSource() = default;
  virtual bool open(int index, int api) = 0;
  virtual bool open(const std::string& name, int api) = 0;
  virtual bool isOpened() const = 0;
  virtual bool set(int property, double value) = 0;
  virtual double get(int property) const = 0;
  virtual std::string getBackendName() const = 0;
  virtual bool read(cv::Mat& frame) = 0;
};

/// A new VideoCapture behind the interface, or nullptr with `why` set (the library could
/// not be loaded: dlerror's text). Thread-safe; the library stays loaded once it is.
std::unique_ptr<VideoSource> new_video_source(std::string& why);

}  // namespace tipcast::devices

/// The library's one export (C linkage, looked up by name).
#define TIPCAST_VIDEO_SOURCE_FACTORY "tipcast_devices_new_video_source"
