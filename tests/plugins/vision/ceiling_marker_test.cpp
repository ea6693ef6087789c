// tipcast::vision::CeilingMarkerFinder and MarkerPositionModel on ceilings rendered by the
// rig's webcam (tipcast::rig::Webcam): static positions with and without the taught table,
// motion blur, the marker out of view, distractors and bad frames.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <optional>
#include <vector>

#include "tipcast/rig/webcam.hpp"
#include "tipcast/vision/ceiling_marker.hpp"

using namespace tipcast::vision;
using tipcast::rig::Webcam;
using tipcast::rig::WebcamParams;

namespace {

/// A frame with the platform moving at `speed` through x at mid-exposure.
cv::Mat frame_at(Webcam& cam, double x, double speed = 0) {
  const auto& f = cam.next();
  std::vector<double> xs;
  for (auto t : f.blur_times) xs.push_back(x + speed * tipcast::time_to_seconds(t - f.mid));
  cv::Mat m = cam.render(xs);
  cam.advance();
  return m;
}

MarkerPositionModel taught_model(std::uint64_t seed, double start, double step, int count) {
  Webcam cam(WebcamParams{}, seed);
  CeilingMarkerFinder finder;
  MarkerPositionModel model;
  model.table_start = start;
  model.table_step = step;
  for (int k = 0; k < count; ++k) {
    const MarkerFix fix = finder.find(frame_at(cam, start + k * step));
    if (fix.status != MarkerStatus::found) throw std::runtime_error("teaching frame without the marker");
    model.table_columns.push_back(fix.column);
  }
  model.validate();
  return model;
}

}  // namespace

TEST(CeilingMarker, FindsTheMarkerWhereTheWebcamDrewIt) {
  Webcam cam(WebcamParams{}, 3);
  CeilingMarkerFinder finder;
  double worst = 0;
  for (double x = -1.3; x <= 1.3; x += 0.037) {
    const cv::Point2d truth = cam.marker_pixel(x);
    const MarkerFix fix = finder.find(frame_at(cam, x));
    ASSERT_EQ(fix.status, MarkerStatus::found) << x;
    worst = std::max(worst, std::abs(fix.column - truth.x));
    EXPECT_NEAR(fix.row, truth.y, 0.1);
    EXPECT_NEAR(fix.area, 90, 15);  // the black area after the shape opening: 100 px on the axis
  }
  EXPECT_LT(worst, 0.25);  // 1 mm on the ceiling
}

TEST(CeilingMarker, PixelGainAloneErrsLikeSection421AndTheTaughtTableCorrectsIt) {
  const MarkerPositionModel model = taught_model(1, -1.35, 0.05, 55);
  Webcam cam(WebcamParams{}, 2);  // other noise than the teaching frames
  CeilingMarkerFinder finder;
  double worst_gain = 0, worst_table = 0, gain_at_1_2 = 0;
  for (double x = -1.3; x <= 1.3001; x += 0.013) {
    const MarkerFix fix = finder.find(frame_at(cam, x));
    ASSERT_EQ(fix.status, MarkerStatus::found) << x;
    worst_gain = std::max(worst_gain, std::abs(model.position_from_gain(fix.column) - x));
    worst_table = std::max(worst_table, std::abs(model.position(fix.column) - x));
  }
  gain_at_1_2 = std::abs(model.position_from_gain(finder.find(frame_at(cam, 1.2)).column) - 1.2);
  // The rig's lens gives the thesis's 28 mm at 1.2 m off-axis (section 4.2.1) ...
  EXPECT_NEAR(gain_at_1_2, 0.028, 0.004);
  EXPECT_GT(worst_gain, 0.025);
  // ... and the table taught every 50 mm (section 4.2.2: 12 mm on the real webcam) removes
  // nearly all of it: what is left is interpolation between taught points and pixel noise.
  EXPECT_LT(worst_table, 0.003);
}

TEST(CeilingMarker, EquationThreeTenGivesTheGainFromAdjacentImages) {
  const std::vector<double> cols = {320.0, 308.5, 297.0, 285.5};
  EXPECT_NEAR(pixel_gain_from_columns(cols, 0.05), 0.05 / 11.5, 1e-12);
  EXPECT_THROW(pixel_gain_from_columns({1.0}, 0.05), std::invalid_argument);
  EXPECT_THROW(pixel_gain_from_columns({3.0, 3.0}, 0.05), std::invalid_argument);
}

TEST(CeilingMarker, TheTableInterpolatesBetweenAndExtrapolatesBeyondItsPoints) {
  MarkerPositionModel m;
  m.table_start = -0.1;
  m.table_step = 0.05;
  m.table_columns = {340.0, 330.0, 318.0, 305.0};  // positions -0.1, -0.05, 0, 0.05
  EXPECT_FALSE(tipcast::check_fields(m));
  EXPECT_DOUBLE_EQ(m.position(340.0), -0.1);
  EXPECT_DOUBLE_EQ(m.position(318.0), 0.0);
  EXPECT_NEAR(m.position(324.0), -0.025, 1e-12);
  EXPECT_NEAR(m.position(311.5), 0.025, 1e-12);
  EXPECT_NEAR(m.position(350.0), -0.15, 1e-12);  // first segment's slope
  EXPECT_NEAR(m.position(292.0), 0.10, 1e-12);   // last segment's slope
  m.table_columns = {340.0, 330.0, 331.0};
  const auto problem = tipcast::check_fields(m);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "table_columns");
  EXPECT_THROW(tipcast::require_valid_fields(m), std::invalid_argument);
  m.table_columns = {};
  EXPECT_DOUBLE_EQ(m.position(319.5), 0.0);
  EXPECT_NEAR(m.position(319.5 - 100), 100 * 2.4 / 554.3, 1e-12);
}

TEST(CeilingMarker, SlowMotionIsTrackedAndFastMotionLosesTheMarker) {
  // Section 4.2.3: clear at 4-30 cm/s, unrecognisable from 60-80 cm/s.
  CeilingMarkerFinder finder;
  const MarkerPositionModel model = taught_model(1, -1.35, 0.05, 55);
  for (double speed : {0.04, 0.2, 0.3}) {
    Webcam cam(WebcamParams{}, 5);
    int found = 0;
    double worst = 0;
    for (double x = -0.8; x <= 0.8; x += 0.1) {
      const MarkerFix fix = finder.find(frame_at(cam, x, speed));
      if (fix.status != MarkerStatus::found) continue;
      ++found;
      worst = std::max(worst, std::abs(model.position(fix.column) - x));
    }
    EXPECT_EQ(found, 17) << speed;
    EXPECT_LT(worst, 0.003) << speed;  // the streak's centre is the mid-exposure position
  }
  // Blur shrinks the black area. With the thesis's strictness (area within 80 % of the still
  // marker's, nearly square) the marker is lost at 0.8 m/s; the default tolerance keeps it
  // longer but not beyond 1.5 m/s.
  CeilingMarkerParams strict_p;
  strict_p.min_area_ratio = 0.8;
  strict_p.max_aspect = 1.25;
  CeilingMarkerFinder strict(strict_p);
  for (double speed : {0.04, 0.2, 0.3}) {
    Webcam cam(WebcamParams{}, 6);
    for (double x = -0.8; x <= 0.8; x += 0.1) EXPECT_EQ(strict.find(frame_at(cam, x, speed)).status, MarkerStatus::found) << speed;
  }
  for (auto [f, speed] : {std::pair{&strict, 0.8}, std::pair{&finder, 1.5}}) {
    Webcam cam(WebcamParams{}, 5);
    int found = 0;
    for (double x = -0.8; x <= 0.8; x += 0.1) found += f->find(frame_at(cam, x, speed)).status == MarkerStatus::found;
    EXPECT_EQ(found, 0) << speed;
  }
}

TEST(CeilingMarker, NoMarkerInViewIsAMissNeverAFix) {
  Webcam cam(WebcamParams{}, 9);
  CeilingMarkerFinder finder;
  for (int i = 0; i < 40; ++i) {
    EXPECT_EQ(finder.find(frame_at(cam, 2.0 + 0.05 * i)).status, MarkerStatus::no_marker) << i;
  }
}

TEST(CeilingMarker, ShapeAndAreaMatchingIgnoreDarkThingsThatAreNotTheMarker) {
  Webcam cam(WebcamParams{}, 11);
  CeilingMarkerFinder finder;
  cv::Mat frame = frame_at(cam, 0.3);
  const cv::Point2d truth = cam.marker_pixel(0.3);
  cv::rectangle(frame, cv::Rect(20, 400, 300, 4), cv::Scalar(5), cv::FILLED);   // a cable
  cv::rectangle(frame, cv::Rect(450, 60, 60, 60), cv::Scalar(5), cv::FILLED);   // a lamp housing
  cv::rectangle(frame, cv::Rect(500, 300, 5, 5), cv::Scalar(5), cv::FILLED);    // a speck
  cv::circle(frame, cv::Point(100, 100), 40, cv::Scalar(5), 3);                 // a ring
  const MarkerFix fix = finder.find(frame);
  ASSERT_EQ(fix.status, MarkerStatus::found);
  EXPECT_NEAR(fix.column, truth.x, 0.2);
  EXPECT_NEAR(fix.row, truth.y, 0.2);
  EXPECT_EQ(fix.candidates, 1);
}

TEST(CeilingMarker, BadFramesAreReportedNotMeasured) {
  CeilingMarkerFinder finder;
  EXPECT_EQ(finder.find(cv::Mat()).status, MarkerStatus::bad_image);
  EXPECT_EQ(finder.find(cv::Mat(480, 640, CV_8UC3, cv::Scalar(180, 180, 180))).status, MarkerStatus::bad_image);
  EXPECT_EQ(finder.find(cv::Mat(480, 640, CV_16U, cv::Scalar(180))).status, MarkerStatus::bad_image);
  EXPECT_EQ(finder.find(cv::Mat(4, 4, CV_8U, cv::Scalar(0))).status, MarkerStatus::no_marker);  // too small to hold it
  EXPECT_EQ(finder.find(cv::Mat(480, 640, CV_8U, cv::Scalar(0))).status, MarkerStatus::no_marker);  // all black
}

TEST(CeilingMarker, AMarkerCutByTheFramesEdgeIsAMiss) {
  Webcam cam(WebcamParams{}, 12);
  CeilingMarkerFinder finder;
  // The marker's centre leaves the frame at about 1.39 m; from where it touches the edge on, no fix.
  for (double x = 1.37; x < 1.5; x += 0.01) {
    const double u = cam.marker_pixel(x).x;
    const MarkerFix fix = finder.find(frame_at(cam, x));
    if (u < 6) {
      EXPECT_EQ(fix.status, MarkerStatus::no_marker) << x;
    }
    if (fix.status == MarkerStatus::found) {
      EXPECT_NEAR(fix.column, u, 0.25) << x;
    }
  }
}
