// libtipcast_devices_videoio.so: cv::VideoCapture behind tipcast::devices::VideoSource
// (see tipcast/devices/video_source.hpp for why it is a library of its own).
#include <opencv2/videoio.hpp>

#include "tipcast/devices/video_source.hpp"

namespace {

class VideoCaptureSource final : public tipcast::devices::VideoSource {
 public:
  bool open(int index, int api) override { return cap_.open(index, api); }
  bool open(const std::string& name, int api) override { return cap_.open(name, api); }
  bool isOpened() const override { return cap_.isOpened(); }
  bool set(int property, double value) override { return cap_.set(property, value); }
  double get(int property) const override { return cap_.get(property); }
  std::string getBackendName() const override { return cap_.getBackendName(); }
  bool read(cv::Mat& frame) override { return cap_.read(frame); }

 private:
  cv::VideoCapture cap_;
};

}  // namespace

extern "C" __attribute__((visibility("default"))) tipcast::devices::VideoSource* tipcast_devices_new_video_source() {
  return new VideoCaptureSource();
}
