// Cost of one image-channel frame (server/src/image_channel.cpp): PNG through libpng, then
// base64 into the CompressedImage JSON text, for frames rendered by the simulated rig's own
// cameras at their default sizes (tipcast::rig::LedCamera 430 x 64 at ~60 fps,
// tipcast::rig::Webcam 640 x 480 at ~30 fps), the tip still and the platform at rest.
//
//   BM_CompressedImageJson/camera   whole message
//   BM_CompressedImageJson/webcam
//   BM_EncodeGray/camera            the PNG alone
//   BM_EncodeGray/webcam
//
// Counters: png_bytes and json_bytes per frame. A server sending image_rate frames per second
// per subscriber spends about (time per frame) x image_rate per image channel and second
// once per frame encoded (the text is shared by every subscriber due for it).
#include <vector>

#include <benchmark/benchmark.h>

#include "../../core/src/png_frames.hpp"
#include "../../server/src/image_channel.hpp"
#include "tipcast/rig/led_camera.hpp"
#include "tipcast/sdk/image.hpp"
#include "tipcast/rig/webcam.hpp"

namespace {

cv::Mat camera_frame() {
  tipcast::rig::LedCamera cam(tipcast::rig::LedCameraParams{}, 1);
  const std::vector<double> w(cam.next().blur_times.size(), 0.0);
  return cam.render(w);
}

cv::Mat webcam_frame() {
  tipcast::rig::Webcam cam(tipcast::rig::WebcamParams{}, 1);
  const std::vector<double> x(cam.next().blur_times.size(), 0.0);
  return cam.render(x);
}

cv::Mat frame(int which) { return which == 0 ? camera_frame() : webcam_frame(); }
const char* label(int which) { return which == 0 ? "camera 430x64" : "webcam 640x480"; }

void BM_CompressedImageJson(benchmark::State& state) {
  tipcast::Message msg;
  msg.t = 1'234'567'890;
  msg.t_avail = 1'331'000'000;
  msg.seq = 74;
  msg.payload = tipcast::make_image(frame(static_cast<int>(state.range(0))));
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string json = tipcast::server::compressed_image_json(msg, "rig");
    bytes = json.size();
    benchmark::DoNotOptimize(json.data());
  }
  state.counters["json_bytes"] = static_cast<double>(bytes);
  state.SetLabel(label(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_CompressedImageJson)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_EncodeGray(benchmark::State& state) {
  const cv::Mat mat = frame(static_cast<int>(state.range(0)));
  std::size_t bytes = 0;
  for (auto _ : state) {
    const auto png = tipcast::png_frames::encode_gray(mat);
    bytes = png.size();
    benchmark::DoNotOptimize(png.data());
  }
  state.counters["png_bytes"] = static_cast<double>(bytes);
  state.SetLabel(label(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_EncodeGray)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
