// devices.camera's parameters: what to open and what to ask of it, how frames are timed,
// the hand-over queue, the reconnect backoff (ReconnectParams).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "tipcast/devices/reconnect.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::devices {

struct CameraParams {
  std::string source = "0";        ///< camera index, device path, video file or URL
  std::string api = "auto";        ///< auto, v4l2, ffmpeg or gstreamer
  int width = 0, height = 0;       ///< px; 0: the camera's
  double fps = 0.0;                ///< Hz; 0: the camera's
  double exposure = 0.0;           ///< s; 0: automatic exposure
  double assumed_exposure = 0.016; ///< s
  double latency = 0.0;            ///< s
  std::string timestamps = "auto"; ///< auto or arrival
  bool paced = true, loop = false;
  std::int64_t queue = 4;
  ReconnectParams reconnect;

  static void describe(FieldList<CameraParams>& f) {
    using S = CameraParams;
    f.field(&S::source, "device", "camera index (0 is /dev/video0), device path, video file or URL");
    f.field(&S::api, "api", "OpenCV backend: auto, v4l2, ffmpeg or gstreamer").choices({"auto", "v4l2", "ffmpeg", "gstreamer"});
    f.field(&S::width, "width", "requested frame width (0: the camera's)").unit("px").range(0, 100000);
    f.field(&S::height, "height", "requested frame height (0: the camera's)").unit("px").range(0, 100000);
    f.field(&S::fps, "fps", "requested frame rate (0: the camera's)").unit("Hz").range(0, 10000);
    f.field(&S::exposure, "exposure", "requested exposure time, manual exposure (0: the camera's automatic exposure)")
        .unit("s")
        .range(0, 10);
    f.field(&S::assumed_exposure, "assumed_exposure",
            "exposure taken for timestamps when `exposure` is 0 (16 ms: section 4.2.5)")
        .unit("s")
        .range(0, 10);
    f.field(&S::latency, "latency", "transfer delay subtracted from arrival-based capture times").unit("s").range(0, 10);
    f.field(&S::timestamps, "timestamps", "capture time from: auto (the backend's when usable) or arrival")
        .choices({"auto", "arrival"});
    f.field(&S::paced, "paced", "video files: release each frame at its presentation time");
    f.field(&S::loop, "loop", "video files: start again at the end");
    f.field(&S::queue, "queue", "frames that may wait for the pipeline before the oldest is dropped").range(1, 10000);
    f.fields_of(&S::reconnect);
  }
  std::optional<FieldProblem> validate() const { return reconnect.validate(); }
};

}  // namespace tipcast::devices
