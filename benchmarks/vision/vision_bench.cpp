// Per-frame cost of the vision nodes' work (issue 5's goals: a 640 x 480 full search in 1 ms
// or less, window tracking in 50 us or less, one core; the thesis took 116 ms per image).
// OpenCV runs sequentially, as in the nodes (tipcast/opencv_threads.hpp): one core's figures.
//
//   LedFullSearch/640x480    whole-frame search (the fallback), spot at a random place
//   LedFullSearch/430x64     the same on the rig camera's frame
//   LedWindowTracking        a spot moving along a sine, tracked in the 100 x 20 window
//   CeilingMarker/640x480    the webcam frame: closing, threshold, opening, components
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

#include "tipcast/rig/led_camera.hpp"
#include "tipcast/rig/webcam.hpp"
#include "tipcast/vision/ceiling_marker.hpp"
#include "tipcast/vision/led_tracker.hpp"

namespace {

using namespace tipcast::vision;

cv::Mat spot_frame(int width, int height, double x, double y, std::uint64_t seed) {
  cv::Mat f(height, width, CV_32F);
  cv::RNG rng(seed);
  rng.fill(f, cv::RNG::NORMAL, 12, 2);
  for (int r = std::max(0, static_cast<int>(y) - 10); r < std::min(height, static_cast<int>(y) + 11); ++r) {
    for (int c = std::max(0, static_cast<int>(x) - 10); c < std::min(width, static_cast<int>(x) + 11); ++c) {
      f.at<float>(r, c) += static_cast<float>(220 * std::exp(-0.5 * ((c - x) * (c - x) + (r - y) * (r - y)) / 4.0));
    }
  }
  cv::Mat out;
  f.convertTo(out, CV_8U);
  return out;
}

void LedFullSearch(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  std::vector<cv::Mat> frames;
  cv::RNG rng(1);
  for (int i = 0; i < 16; ++i) frames.push_back(spot_frame(w, h, rng.uniform(12.0, w - 12.0), rng.uniform(10.0, h - 10.0), i));
  LedTrackerParams p;
  p.roi_width = p.roi_height = 0;  // always the whole frame
  LedTracker tracker(p);
  std::size_t i = 0;
  for (auto _ : state) {
    const LedFix fix = tracker.track(frames[i++ % frames.size()], 0.0);
    benchmark::DoNotOptimize(fix.column);
  }
  state.SetLabel(std::to_string(w) + "x" + std::to_string(h));
}
BENCHMARK(LedFullSearch)->Args({640, 480})->Args({430, 64})->Unit(benchmark::kMicrosecond);

void LedWindowTracking(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  // One 1.5 Hz cycle of a 150 px swing at 60 fps, the spot sharp (the window's work is the same).
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 40; ++i) frames.push_back(spot_frame(w, h, w / 2.0 + 150 * std::sin(2 * M_PI * 1.5 * i / 60.0), h / 2.0, i));
  LedTracker tracker;
  std::size_t i = 0;
  double t = 0;
  for (auto _ : state) {
    const LedFix fix = tracker.track(frames[i++ % frames.size()], t);
    t += 1.0 / 60.0;
    benchmark::DoNotOptimize(fix.column);
  }
  const auto& s = tracker.stats();
  state.counters["full_searches"] = static_cast<double>(s.full_searches);
  state.counters["window_hits"] = static_cast<double>(s.roi_hits);
  state.SetLabel(std::to_string(w) + "x" + std::to_string(h));
}
BENCHMARK(LedWindowTracking)->Args({640, 480})->Args({430, 64})->Unit(benchmark::kMicrosecond);

void CeilingMarker(benchmark::State& state) {
  tipcast::rig::Webcam cam(tipcast::rig::WebcamParams{}, 1);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 8; ++i) {
    const std::vector<double> xs(cam.next().blur_times.size(), -1.0 + 0.25 * i);
    frames.push_back(cam.render(xs));
    cam.advance();
  }
  CeilingMarkerFinder finder;
  std::size_t i = 0;
  for (auto _ : state) {
    const MarkerFix fix = finder.find(frames[i++ % frames.size()]);
    benchmark::DoNotOptimize(fix.column);
  }
  state.SetLabel("640x480");
}
BENCHMARK(CeilingMarker)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
