// devices.camera: a camera through OpenCV VideoCapture (a V4L2 device such as the thesis's
// tip-LED camera or the upward webcam), or a video file or URL for tests and replays.
//
//   camera / file / URL (OpenCV) --> [devices.camera] --> image (image) 8-bit grey frames
//
// Each frame is converted to 8-bit grey (BGR, BGRA or 16-bit frames included) and
// published with `t` its capture time (mid-exposure) and `t_avail` when it reached the
// pipeline. The capture time comes from, per `timestamps`:
//   auto     the backend's time when it has a usable one: a V4L2 buffer timestamp
//            (CLOCK_MONOTONIC, the host's steady clock; UVC drivers take it at the
//            frame's start of transfer, so minus half the exposure), or a video file's
//            presentation time after its first frame; else the arrival (below)
//   arrival  when read() returned, minus `latency`, minus half the exposure
// "The exposure" is `exposure` when it is set, else `assumed_exposure` (16 ms, the
// thesis camera's, section 4.2.5). A V4L2 timestamp more than 1 s from the arrival (a
// driver using another clock) is not usable. A video file is played at its own pace
// (frame k released at its presentation time after the start, `paced`), from the start
// again at its end when `loop` is set, else it ends with an event; a network stream gives
// no host-related time, so `auto` uses the arrival.
//
// width, height, fps and exposure are requested when non-zero; what the backend granted is
// read back and reported in an event (many backends ignore some of them). Faults: a
// camera that cannot be opened (missing, busy, no permission) or stops delivering is an
// event with the reason, counted, and reopened with backoff; an empty or unconvertible
// frame is dropped and counted. If the pipeline falls behind, frames beyond `queue` wait
// no longer: the oldest are dropped and counted. Capture runs on the node's own thread;
// process() never waits. Needs the realtime clock.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "tipcast/devices/device_thread.hpp"
#include "tipcast/sdk/image.hpp"
#include "tipcast/devices/video_source.hpp"
#include "tipcast/sdk/node.hpp"
#include "tipcast/opencv_threads.hpp"
#include "tipcast/sdk/plugin.hpp"

#include "camera_params.hpp"
#include "device_node.hpp"

namespace tipcast::devices {

KindDescriptor camera_kind();

namespace {

using SteadyClock = std::chrono::steady_clock;

struct Frame {
  double capture_s = 0.0;  ///< steady-clock seconds, mid-exposure
  double arrival_s = 0.0;  ///< when it was handed over
  std::optional<double> pts_s;  ///< a file's presentation time after its first frame
  cv::Mat gray;
};

int capture_api(const std::string& name) {
  return name == "v4l2" ? cv::CAP_V4L2 : name == "ffmpeg" ? cv::CAP_FFMPEG : name == "gstreamer" ? cv::CAP_GSTREAMER : cv::CAP_ANY;
}

/// The capture thread: opens, reads, converts, timestamps and hands over frames.
class CaptureThread {
 public:
  CaptureThread(CameraParams s, Handoff<Frame>& frames, Handoff<DeviceNote>& events)
      : s_(std::move(s)), api_(capture_api(s_.api)), frames_(frames), events_(events) {}
  ~CaptureThread() { stop(); }
  void start() { thread_ = std::thread([this] { run(); }); }
  void stop() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  std::uint64_t bad_frames() const { return bad_.load(); }

 private:
  /// Sleeps until `until` or stop(); false when stopped.
  bool sleep_until(SteadyClock::time_point until) {
    std::unique_lock lock(mutex_);
    return !cv_.wait_until(lock, until, [&] { return stop_; });
  }
  bool stopping() {
    std::lock_guard lock(mutex_);
    return stop_;
  }
  bool sleep_backoff() {
    const bool awake = sleep_until(SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                                            std::chrono::duration<double>(backoff_s_)));
    backoff_s_ = std::min(backoff_s_ * 2.0, s_.reconnect.max_s);
    return awake;
  }

  bool is_file() const {
    std::error_code ec;
    return std::filesystem::is_regular_file(s_.source, ec);
  }

  std::string why_not_open() const {
    std::error_code ec;
    const bool numeric = !s_.source.empty() && std::all_of(s_.source.begin(), s_.source.end(), ::isdigit);
    const std::string path = numeric ? "/dev/video" + s_.source : s_.source;
    if (s_.source.find("://") != std::string::npos) return "cannot open stream " + s_.source + " (unreachable, or no backend for it)";
    if (!std::filesystem::exists(path, ec)) return "cannot open " + path + ": no such device or file (is the camera plugged in? ls /dev/video*)";
    if (path.rfind("/dev/", 0) == 0 && ::access(path.c_str(), R_OK | W_OK) != 0 && errno == EACCES) {
      return "cannot open " + path + ": permission denied (add the user to the group video and log in again)";
    }
    return "cannot open " + path + " (busy, not a camera, or an unsupported format)";
  }

  bool open(VideoSource& cap) {
    const bool numeric = !s_.source.empty() && std::all_of(s_.source.begin(), s_.source.end(), ::isdigit);
    // A device node that is not there: say so at once rather than let every backend try.
    std::error_code ec;
    const std::string path = numeric ? "/dev/video" + s_.source : s_.source;
    if (path.rfind("/dev/", 0) == 0 && !std::filesystem::exists(path, ec)) return false;
    const bool ok = numeric ? cap.open(std::stoi(s_.source), api_) : cap.open(s_.source, api_);
    if (!ok || !cap.isOpened()) return false;
    if (s_.width > 0) cap.set(cv::CAP_PROP_FRAME_WIDTH, s_.width);
    if (s_.height > 0) cap.set(cv::CAP_PROP_FRAME_HEIGHT, s_.height);
    if (s_.fps > 0) cap.set(cv::CAP_PROP_FPS, s_.fps);
    if (s_.exposure > 0) {
      // V4L2: manual exposure (V4L2_EXPOSURE_MANUAL = 1), exposure_absolute in 100 us units.
      cap.set(cv::CAP_PROP_AUTO_EXPOSURE, 1);
      cap.set(cv::CAP_PROP_EXPOSURE, s_.exposure / 100e-6);
    }
    backend_ = cap.getBackendName();
    std::string text = "opened " + s_.source + " (" + backend_ + "): " +
                       std::to_string(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH))) + "x" +
                       std::to_string(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT))) + " at " +
                       std::to_string(cap.get(cv::CAP_PROP_FPS)).substr(0, 6) + " fps";
    if (s_.width > 0 || s_.height > 0 || s_.fps > 0) {
      text.append("; asked ").append(std::to_string(s_.width)).append("x").append(std::to_string(s_.height));
      text.append(" at ").append(std::to_string(s_.fps).substr(0, 6)).append(" fps");
    }
    if (s_.exposure > 0) text.append(", exposure reads ").append(std::to_string(cap.get(cv::CAP_PROP_EXPOSURE)));
    events_.push(DeviceNote{DeviceNote::Kind::opened, text});
    return true;
  }

  /// 8-bit grey, or empty when the frame cannot be used.
  static cv::Mat to_gray(const cv::Mat& frame) {
    if (frame.empty()) return {};
    cv::Mat eight = frame;
    if (frame.depth() == CV_16U) frame.convertTo(eight, CV_8U, 1.0 / 257.0);
    else if (frame.depth() != CV_8U) return {};
    cv::Mat gray;
    switch (eight.channels()) {
      case 1: gray = eight.clone(); break;
      case 3: cv::cvtColor(eight, gray, cv::COLOR_BGR2GRAY); break;
      case 4: cv::cvtColor(eight, gray, cv::COLOR_BGRA2GRAY); break;
      default: return {};
    }
    return gray;
  }

  void run() {
    backoff_s_ = s_.reconnect.min_s;
    while (!stopping()) {
      std::string no_videoio;
      const std::unique_ptr<VideoSource> source = new_video_source(no_videoio);
      if (!source || !open(*source)) {
        opens_failed_ += 1;
        events_.push(DeviceNote{DeviceNote::Kind::warning, (source ? why_not_open() : no_videoio) + "; retrying in " +
                                                               std::to_string(backoff_s_).substr(0, 4) + " s"});
        if (!sleep_backoff()) return;
        continue;
      }
      VideoSource& cap = *source;
      const bool file = is_file();
      const auto started = SteadyClock::now();
      const double exposure = s_.exposure > 0 ? s_.exposure : s_.assumed_exposure;
      double first_pts = -1.0, pts_base = 0.0, last_pts = 0.0;
      int misses = 0;
      bool delivered = false;
      while (!stopping()) {
        cv::Mat frame;
        const bool ok = cap.read(frame);
        auto arrival = SteadyClock::now();
        if (!ok) {
          if (file && s_.loop && delivered) {
            // From the start again, times continuing after the last frame.
            pts_base = last_pts + (s_.fps > 0 ? 1.0 / s_.fps : 1.0 / std::max(cap.get(cv::CAP_PROP_FPS), 1.0));
            first_pts = -1.0;
            cap.set(cv::CAP_PROP_POS_FRAMES, 0);
            if (cap.read(frame)) {
              arrival = SteadyClock::now();
            } else {
              break;
            }
          } else if (file) {
            events_.push(DeviceNote{DeviceNote::Kind::event, "end of " + s_.source});
            sleep_until(SteadyClock::time_point::max());
            return;
          } else if (++misses < 10) {
            continue;
          } else {
            events_.push(DeviceNote{DeviceNote::Kind::warning, "camera " + s_.source +
                                                                    " stopped delivering frames; reopening in " +
                                                                    std::to_string(backoff_s_).substr(0, 4) + " s"});
            break;
          }
        }
        misses = 0;
        const double pos_s = cap.get(cv::CAP_PROP_POS_MSEC) * 1e-3;
        cv::Mat gray = to_gray(frame);
        if (gray.empty()) {
          bad_.fetch_add(1);
          events_.push(DeviceNote{DeviceNote::Kind::warning, "unusable frame (empty or of an unsupported type) dropped"});
          continue;
        }
        delivered = true;
        backoff_s_ = s_.reconnect.min_s;
        double capture_s = steady_seconds(arrival) - s_.latency - exposure / 2;
        std::optional<double> pts_s;
        if (file && s_.timestamps != "arrival") {
          if (first_pts < 0) first_pts = pos_s;
          const double pts = pts_base + pos_s - first_pts;
          last_pts = pts;
          const auto release = started + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(pts));
          if (s_.paced && !sleep_until(release)) return;
          capture_s = steady_seconds(started) + pts;
          pts_s = pts;
        } else if (!file && s_.timestamps != "arrival" && backend_ == "V4L2") {
          const double arrival_s = steady_seconds(arrival);
          if (pos_s > arrival_s - 1.0 && pos_s <= arrival_s + 1e-3) capture_s = pos_s - exposure / 2;
        }
        frames_.push(Frame{capture_s, steady_seconds(SteadyClock::now()), pts_s, std::move(gray)});
      }
      if (!sleep_backoff()) return;
    }
  }

  CameraParams s_;
  int api_;  ///< the OpenCV backend (cv::CAP_*)
  Handoff<Frame>& frames_;
  Handoff<DeviceNote>& events_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  double backoff_s_ = 0.5;
  std::string backend_;
  std::uint64_t opens_failed_ = 0;
  std::atomic<std::uint64_t> bad_{0};
};

class CameraNode final : public DeviceNode<Frame> {
 public:
  CameraNode() : DeviceNode("devices.camera") {}

  void setup(NodeSpec& spec) override {
    spec.source();
    spec.device();
    image_out_ = spec.output("image", MessageType::image, "8-bit grey frame; t capture (mid-exposure), t_avail arrival");
    spec.params(params_, "camera");
  }

  void configure(ConfigureContext&) override {
    keep_opencv_on_calling_thread();  // the capture thread converts colour frames
  }

 private:
  void start_device(Context&) override {
    items().set_capacity(static_cast<std::size_t>(params_.queue));
    capture_ = std::make_unique<CaptureThread>(params_, items(), events());
    capture_->start();
  }
  void stop_device() override { capture_.reset(); }

  Time arrival(const Frame& f) const override { return clock().to_run_seconds(f.arrival_s); }

  void publish(Context& ctx, const Frame& f) override {
    Time t = clock().to_run_seconds(f.capture_s);
    if (f.pts_s) {
      // A file's frames keep their exact spacing: one anchor, then the presentation times.
      if (!anchor_) anchor_ = t - seconds_to_time(*f.pts_s);
      t = *anchor_ + seconds_to_time(*f.pts_s);
    }
    t = std::clamp(t, Time{0}, ctx.now());
    ctx.publish(image_out_, t, make_image(f.gray));
  }

  std::uint64_t discarded() const override { return items().dropped() + capture_->bad_frames(); }

  OutputPort image_out_;
  CameraParams params_;

  std::unique_ptr<CaptureThread> capture_;
  std::optional<Time> anchor_;
};

}  // namespace

KindDescriptor camera_kind() {
  return kind<CameraNode>("devices.camera",
                          "a camera, video file or stream through OpenCV VideoCapture: 8-bit grey frames with capture times");
}

}  // namespace tipcast::devices
