// The tip-LED camera emulator: spot position, blur, frame timing, lag, drops, determinism.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "tipcast/rig/led_camera.hpp"

using tipcast::Time;
using tipcast::time_to_seconds;
using tipcast::rig::LedCamera;
using tipcast::rig::LedCameraParams;

namespace {

/// Intensity-weighted centroid column of the pixels clearly above the dark background.
double spot_column(const cv::Mat& frame, double floor) {
  cv::Mat lit;
  cv::threshold(frame, lit, floor, 0, cv::THRESH_TOZERO);
  const cv::Moments m = cv::moments(lit);
  return m.m00 > 0 ? m.m10 / m.m00 : -1.0;
}

cv::Mat still_frame(LedCamera& cam, double w) {
  const std::vector<double> ws(cam.next().blur_times.size(), w);
  return cam.render(ws);
}

}  // namespace

TEST(RigLedCamera, StillSpotCentroidIsAtXRestMinusW2602) {
  const LedCameraParams p;
  LedCamera cam(p, 1);
  for (double w : {0.0, 0.01, -0.02, 0.035, 0.0004}) {
    const cv::Mat frame = still_frame(cam, w);
    ASSERT_EQ(frame.type(), CV_8U);
    ASSERT_EQ(frame.cols, 430);
    ASSERT_EQ(frame.rows, 64);
    EXPECT_NEAR(spot_column(frame, p.background + 8 * p.noise), p.x_rest - w * 2602.0, 0.2) << "w = " << w;
    cam.advance();
  }
}

TEST(RigLedCamera, MotionDuringTheExposureBlursTheSpotAroundItsMeanPosition) {
  const LedCameraParams p;
  LedCamera cam(p, 2);
  const std::size_t n = cam.next().blur_times.size();
  std::vector<double> moving;
  double mean = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    moving.push_back(0.004 * static_cast<double>(k) / static_cast<double>(n - 1));  // 4 mm in 16 ms: 10 px
    mean += moving.back() / static_cast<double>(n);
  }
  const cv::Mat blurred = cam.render(moving);
  const double floor = p.background + 8 * p.noise;
  EXPECT_NEAR(spot_column(blurred, floor), p.x_rest - mean * 2602.0, 0.3);
  cam.advance();
  const cv::Mat sharp = still_frame(cam, mean);
  cv::Mat lit_blurred, lit_sharp;
  cv::threshold(blurred, lit_blurred, floor, 255, cv::THRESH_BINARY);
  cv::threshold(sharp, lit_sharp, floor, 255, cv::THRESH_BINARY);
  EXPECT_GT(cv::boundingRect(lit_blurred).width, cv::boundingRect(lit_sharp).width + 5);
  double peak_blurred = 0, peak_sharp = 0;
  cv::minMaxLoc(blurred, nullptr, &peak_blurred);
  cv::minMaxLoc(sharp, nullptr, &peak_sharp);
  EXPECT_LT(peak_blurred, peak_sharp);  // the same light spread wider
}

TEST(RigLedCamera, FrameRateLagAndDropsFollowTheThesis) {
  LedCameraParams p;
  p.drop_probability = 0.05;
  LedCamera cam(p, 3);
  Time previous_start = -1, previous_available = -1;
  double lag_sum = 0.0, lag_sq = 0.0;
  int frames = 0, dropped = 0;
  while (cam.next().start < tipcast::seconds_to_time(60.0)) {
    const auto& f = cam.next();
    if (previous_start >= 0) {
      const double period = time_to_seconds(f.start - previous_start);
      EXPECT_GE(period, 1.0 / 60.0 - 1e-9);
      EXPECT_LE(period, 1.0 / 57.0 + 1e-9);
    }
    EXPECT_EQ(f.mid, f.start + tipcast::seconds_to_time(0.008));
    EXPECT_GT(f.available, f.end);
    EXPECT_GT(f.available, previous_available);
    const double lag = time_to_seconds(f.available - f.mid);
    lag_sum += lag;
    lag_sq += lag * lag;
    dropped += f.dropped ? 1 : 0;
    previous_start = f.start;
    previous_available = f.available;
    ++frames;
    cam.advance();
  }
  const double fps = frames / 60.0;
  EXPECT_GE(fps, 57.0);
  EXPECT_LE(fps, 60.0);
  const double mean = lag_sum / frames, sd = std::sqrt(lag_sq / frames - mean * mean);
  EXPECT_NEAR(mean, 0.097, 0.001);
  EXPECT_NEAR(sd, 0.003, 0.0005);
  EXPECT_NEAR(static_cast<double>(dropped) / frames, 0.05, 0.015);
}

TEST(RigLedCamera, SameSeedSameFramesOtherSeedOtherNoise) {
  const LedCameraParams p;
  LedCamera a(p, 7), b(p, 7), c(p, 8);
  for (int k = 0; k < 5; ++k) {
    const cv::Mat fa = still_frame(a, 0.01 * k), fb = still_frame(b, 0.01 * k), fc = still_frame(c, 0.01 * k);
    EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0);
    EXPECT_GT(cv::norm(fa, fc, cv::NORM_L1), 0.0);
    EXPECT_EQ(a.next().available, b.next().available);
    a.advance();
    b.advance();
    c.advance();
  }
}

TEST(RigLedCamera, SpotOutOfViewLeavesADarkFrame) {
  const LedCameraParams p;
  LedCamera cam(p, 4);
  const cv::Mat frame = still_frame(cam, 0.2);  // 520 px to the left of x_rest
  double peak = 0;
  cv::minMaxLoc(frame, nullptr, &peak);
  EXPECT_LT(peak, p.background + 10 * p.noise);
}

TEST(RigLedCamera, RejectsParametersThatCannotWork) {
  LedCameraParams p;
  p.exposure = 0.02;  // longer than a 60 fps frame
  EXPECT_THROW(LedCamera(p, 1), std::invalid_argument);
  p = {};
  p.fps_min = 70;
  EXPECT_THROW(LedCamera(p, 1), std::invalid_argument);
  p = {};
  p.width = 2;
  EXPECT_THROW(LedCamera(p, 1), std::invalid_argument);
  LedCamera ok(LedCameraParams{}, 1);
  EXPECT_THROW(ok.render(std::vector<double>{0.0}), std::invalid_argument);
}
