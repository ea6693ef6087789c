// The upward webcam emulator: marker position through the pinhole model, lens distortion
// error, motion blur against a simple recognition criterion, frame timing, determinism.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "test_support.hpp"
#include "tipcast/rig/webcam.hpp"

using tipcast::Time;
using tipcast::time_to_seconds;
using tipcast::rig::Webcam;
using tipcast::rig::WebcamParams;

namespace {

struct Blob {
  bool found = false;
  double u = 0, v = 0, area = 0;
  cv::Rect box;
};

/// The thesis's recognition (section 3.2.1, Appendix D.4) reduced to its core: pixels
/// matching the marker's "black" (darker than 25 % of the local ceiling level), their
/// largest connected blob, its area and centroid (cv::moments).
Blob find_marker(const Webcam& cam, const cv::Mat& frame) {
  cv::Mat dark(frame.size(), CV_8U, cv::Scalar(0));
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      if (frame.at<std::uint8_t>(r, c) < 0.25 * cam.ceiling(c, r)) dark.at<std::uint8_t>(r, c) = 255;
    }
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(dark, labels, stats, centroids, 8);
  int best = 0;
  for (int i = 1; i < n; ++i) {
    if (best == 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
  }
  Blob b;
  if (best == 0) return b;
  const cv::Mat mask = labels == best;
  const cv::Moments m = cv::moments(mask, true);
  b.found = m.m00 > 0;
  b.u = m.m10 / m.m00;
  b.v = m.m01 / m.m00;
  b.area = m.m00;
  b.box = cv::Rect(stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
                   stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT));
  return b;
}

/// Recognised: a blob of at least 80 % of the still marker's area, roughly square.
bool recognised(const Blob& b, double still_area) {
  if (!b.found) return false;
  const double aspect = static_cast<double>(b.box.width) / b.box.height;
  return b.area >= 0.8 * still_area && aspect > 0.8 && aspect < 1.25;
}

cv::Mat still_frame(Webcam& cam, double x) {
  const std::vector<double> xs(cam.next().blur_times.size(), x);
  cv::Mat f = cam.render(xs);
  cam.advance();
  return f;
}

/// A frame with the platform moving at `speed` through x = `centre` at mid-exposure.
cv::Mat moving_frame(Webcam& cam, double centre, double speed) {
  const auto& f = cam.next();
  std::vector<double> xs;
  for (Time t : f.blur_times) xs.push_back(centre + speed * time_to_seconds(t - f.mid));
  cv::Mat frame = cam.render(xs);
  cam.advance();
  return frame;
}

}  // namespace

TEST(RigWebcam, StillMarkerCentroidMapsBackToThePlatformThroughThePinholeModel) {
  const WebcamParams p;
  Webcam cam(p, 1);
  const cv::Point2d centre = cam.marker_pixel(0.0);
  EXPECT_NEAR(centre.x, 319.5, 1e-9);
  EXPECT_NEAR(centre.y, 239.5, 1e-9);
  // The field of view is a webcam's: about 60 deg horizontally.
  EXPECT_NEAR(2.0 * std::atan(320.0 / p.focal_px) * 180.0 / M_PI, 60.0, 0.5);
  for (double x : {0.0, 0.004, -0.01, 0.02, -0.05}) {
    const Blob b = find_marker(cam, still_frame(cam, x));
    ASSERT_TRUE(b.found) << x;
    EXPECT_NEAR(cam.platform_from_column(b.u), x, 0.002) << "x = " << x;
    EXPECT_NEAR(b.v, 239.5, 0.3);
  }
  // Forward motion moves the marker towards smaller columns.
  const Blob ahead = find_marker(cam, still_frame(cam, 0.3));
  ASSERT_TRUE(ahead.found);
  EXPECT_LT(ahead.u, 319.5 - 0.3 * p.focal_px / p.ceiling_height * 0.95);
}

TEST(RigWebcam, DistortionErrorGrowsTowardTheEdgeToAbout28mm) {
  const WebcamParams p;
  Webcam cam(p, 2);
  double previous = 0.0;
  for (double x : {0.1, 0.3, 0.6, 0.9, 1.2}) {
    const Blob b = find_marker(cam, still_frame(cam, x));
    ASSERT_TRUE(b.found) << x;
    const double error = std::abs(cam.platform_from_column(b.u) - x);
    std::printf("platform at %.2f m: uncorrected error %.1f mm\n", x, error * 1e3);
    EXPECT_GT(error, previous - 0.001) << x;
    previous = error;
    if (x <= 0.1) {
      EXPECT_LT(error, 0.003);
    }
  }
  EXPECT_NEAR(previous, 0.028, 0.003);  // at 1.2 m, the edge of the useful range
  // Same on the other side.
  const Blob b = find_marker(cam, still_frame(cam, -1.2));
  ASSERT_TRUE(b.found);
  EXPECT_NEAR(std::abs(cam.platform_from_column(b.u) + 1.2), 0.028, 0.003);
}

TEST(RigWebcam, MotionBlurMakesTheMarkerUnrecognisableAtSpeed) {
  const WebcamParams p;
  Webcam cam(p, 3);
  const Blob still = find_marker(cam, still_frame(cam, 0.0));
  ASSERT_TRUE(still.found);
  const double nominal = std::pow(p.marker_size * p.focal_px / p.ceiling_height, 2);
  EXPECT_GT(still.area, 0.6 * nominal);
  EXPECT_LT(still.area, 1.1 * nominal);
  for (double speed : {0.04, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0}) {
    const Blob b = find_marker(cam, moving_frame(cam, 0.0, speed));
    const double aspect = b.found ? static_cast<double>(b.box.width) / b.box.height : 0.0;
    std::printf("%.2f m/s: area %.0f px (still %.0f), aspect %.2f, recognised %d\n", speed, b.area, still.area, aspect,
                recognised(b, still.area));
    if (speed <= 0.3) {
      EXPECT_TRUE(recognised(b, still.area)) << speed;
      // The blur is symmetric about the mid-exposure position: t = mid-exposure is right.
      EXPECT_NEAR(cam.platform_from_column(b.u), 0.0, 0.003) << speed;
    }
    if (speed >= 0.8) {
      EXPECT_FALSE(recognised(b, still.area)) << speed;
    }
  }
}

TEST(RigWebcam, ThirtyFramesPerSecondMidExposureAndLag) {
  const WebcamParams p;
  Webcam cam(p, 4);
  double lag_sum = 0.0;
  int frames = 0;
  Time previous_available = -1;
  while (cam.next().start < tipcast::seconds_to_time(10.0)) {
    const auto& f = cam.next();
    EXPECT_EQ(f.start, static_cast<Time>(std::llround(frames * 1e9 / 30.0)));
    EXPECT_EQ(f.mid, f.start + tipcast::seconds_to_time(p.exposure) / 2);
    EXPECT_EQ(f.blur_times.size(), static_cast<std::size_t>(p.blur_samples));
    EXPECT_GE(f.blur_times.front(), f.start);
    EXPECT_LE(f.blur_times.back(), f.end);
    EXPECT_GT(f.available, previous_available);
    previous_available = f.available;
    const double lag = time_to_seconds(f.available - f.mid);
    EXPECT_NEAR(lag, 0.05, 3.01 * p.lag_spread);
    lag_sum += lag;
    ++frames;
    cam.advance();
  }
  EXPECT_EQ(frames, 300);
  EXPECT_NEAR(lag_sum / frames, 0.05, 0.001);
}

TEST(RigWebcam, SameSeedSameFrames) {
  const WebcamParams p;
  Webcam a(p, 7), b(p, 7), c(p, 8);
  for (double speed : {0.0, 0.3, 1.0}) {
    const cv::Mat fa = moving_frame(a, 0.1, speed), fb = moving_frame(b, 0.1, speed), fc = moving_frame(c, 0.1, speed);
    EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0);
    EXPECT_GT(cv::norm(fa, fc, cv::NORM_INF), 0.0);
  }
}

TEST(RigWebcam, NodeRecordsThirtyFramesPerSecondWithTheMarkerAboveTheStart) {
  tipcast_test::TempDir dir;
  const auto pipeline = (tipcast_test::source_dir() / "pipelines/rig_only.yaml").string();
  const auto r = tipcast_test::run_tipcast(
      {"run", pipeline, "--duration", "2", "--record", (dir / "rec").string(), "--quiet", "--no-server"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = tipcast_test::read_frame_index(dir / "rec/rig.webcam.csv");
  int frames = 0;
  double lag_sum = 0.0, last_t = -1.0;
  for (const auto& f : rows) {
    if (last_t >= 0) {  // whole frame periods apart (a dropped frame leaves a gap of two)
      const double periods = (f.t - last_t) * 30.0;
      EXPECT_NEAR(periods, std::round(periods), 1e-4);
      EXPECT_GE(std::round(periods), 1.0);
      EXPECT_LE(std::round(periods), 2.0);
    }
    last_t = f.t;
    lag_sum += f.t_avail - f.t;
    ++frames;
  }
  ASSERT_GT(frames, 0);
  const std::string first_file = rows.front().file;
  EXPECT_GE(frames, 56);  // 2 s at 30 fps, 1 % dropped; the last frames arrive after the run
  EXPECT_LE(frames, 60);
  EXPECT_NEAR(lag_sum / frames, 0.05, 0.002);
  // Before the step (t < 1 s) the platform is at its start, right below the marker.
  const cv::Mat frame = cv::imread((dir / "rec" / first_file).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(frame.type(), CV_8U);
  ASSERT_EQ(frame.cols, 640);
  ASSERT_EQ(frame.rows, 480);
  const Webcam cam(WebcamParams{}, 1);
  const Blob b = find_marker(cam, frame);
  ASSERT_TRUE(b.found);
  EXPECT_NEAR(cam.platform_from_column(b.u), 0.0, 0.002);
}
