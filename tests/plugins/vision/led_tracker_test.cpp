// tipcast::vision::LedTracker on synthetic frames with known sub-pixel spot centres, motion
// blur, missing spots, noise and bad frames, and on the rig's own tip-LED camera frames.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

#include "tipcast/rig/led_camera.hpp"
#include "tipcast/vision/led_tracker.hpp"

using namespace tipcast::vision;

namespace {

struct Scene {
  int width = 430, height = 64;
  double background = 12, peak = 220, sigma = 2, noise = 2;
};

/// A Gaussian spot whose centre moves uniformly from x0 to x1 during the exposure (drawn at
/// 64 instants), on a noisy background; seeded, so every run draws the same frame.
cv::Mat spot_frame(const Scene& s, double x0, double x1, double y, std::uint64_t seed) {
  cv::Mat f(s.height, s.width, CV_32F, cv::Scalar(s.background));
  const int n = x0 == x1 ? 1 : 64;
  for (int k = 0; k < n; ++k) {
    const double x = n == 1 ? x0 : x0 + (x1 - x0) * (k + 0.5) / n;
    for (int r = 0; r < s.height; ++r) {
      float* row = f.ptr<float>(r);
      for (int c = 0; c < s.width; ++c) {
        const double d2 = ((c - x) * (c - x) + (r - y) * (r - y)) / (s.sigma * s.sigma);
        if (d2 < 50) row[c] += static_cast<float>(s.peak / n * std::exp(-0.5 * d2));
      }
    }
  }
  cv::Mat noise(s.height, s.width, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0, s.noise);
  f += noise;
  cv::Mat out;
  f.convertTo(out, CV_8U);  // rounds and saturates
  return out;
}

cv::Mat noise_frame(const Scene& s, std::uint64_t seed) {
  cv::Mat f(s.height, s.width, CV_32F);
  cv::RNG rng(seed);
  rng.fill(f, cv::RNG::NORMAL, s.background, s.noise);
  cv::Mat out;
  f.convertTo(out, CV_8U);
  return out;
}

}  // namespace

TEST(LedTracker, FindsStillSpotsAtKnownSubPixelCentres) {
  const Scene s;
  LedTracker tracker;
  cv::RNG rng(7);
  double worst_x = 0, worst_y = 0;
  for (int i = 0; i < 200; ++i) {
    tracker.reset();
    const double x = rng.uniform(10.0, 420.0), y = rng.uniform(12.0, 52.0);
    const LedFix fix = tracker.track(spot_frame(s, x, x, y, 100 + i), 0.0);
    ASSERT_EQ(fix.status, LedStatus::found) << i;
    worst_x = std::max(worst_x, std::abs(fix.column - x));
    worst_y = std::max(worst_y, std::abs(fix.row - y));
  }
  // The thesis's camera reads whole pixels (0.4 mm); the centroid resolves a twentieth of one.
  EXPECT_LT(worst_x, 0.05);
  EXPECT_LT(worst_y, 0.05);
}

TEST(LedTracker, StaysSubPixelInHeavyNoise) {
  Scene s;
  s.noise = 8;  // four times the rig's temporal noise
  LedTracker tracker;
  double worst = 0;
  for (int i = 0; i < 100; ++i) {
    tracker.reset();
    const double x = 50.3 + 3.17 * i;
    const LedFix fix = tracker.track(spot_frame(s, x, x, 31.4, 500 + i), 0.0);
    ASSERT_EQ(fix.status, LedStatus::found) << i;
    worst = std::max(worst, std::abs(fix.column - x));
  }
  EXPECT_LT(worst, 0.25);
}

TEST(LedTracker, FramesWithoutASpotAreMissesNeverFixes) {
  const Scene s;
  LedTracker tracker;
  for (int i = 0; i < 300; ++i) {
    const LedFix fix = tracker.track(noise_frame(s, 1000 + i), i / 60.0);
    EXPECT_EQ(fix.status, LedStatus::no_spot) << i;
  }
  EXPECT_EQ(tracker.stats().misses, 300u);
  EXPECT_EQ(tracker.stats().found, 0u);
}

TEST(LedTracker, MissingFramesInASequenceAreCountedAndTrackingResumes) {
  const Scene s;
  LedTracker tracker;
  int found = 0;
  for (int i = 0; i < 60; ++i) {
    const double t = i / 60.0, x = 215 + 120 * std::sin(2 * M_PI * 1.5 * t);
    const bool lit = i % 10 != 5;  // every tenth frame the LED is hidden
    const LedFix fix = tracker.track(lit ? spot_frame(s, x, x, 32, i) : noise_frame(s, i), t);
    if (!lit) {
      EXPECT_EQ(fix.status, LedStatus::no_spot);
      continue;
    }
    ASSERT_EQ(fix.status, LedStatus::found) << i;
    EXPECT_NEAR(fix.column, x, 0.05);
    ++found;
  }
  EXPECT_EQ(found, 54);
  EXPECT_EQ(tracker.stats().misses, 6u);
}

TEST(LedTracker, TracksInThePredictedWindowAndFallsBackToTheWholeFrame) {
  const Scene s;
  LedTracker windowed;
  LedTrackerParams whole_p;
  whole_p.roi_width = whole_p.roi_height = 0;
  LedTracker whole(whole_p);
  for (int i = 0; i < 120; ++i) {
    const double t = i / 60.0, x = 215 + 150 * std::sin(2 * M_PI * 1.2 * t);
    const cv::Mat frame = spot_frame(s, x, x, 30.5, 3000 + i);
    const LedFix a = windowed.track(frame, t), b = whole.track(frame, t);
    ASSERT_EQ(a.status, LedStatus::found) << i;
    ASSERT_EQ(b.status, LedStatus::found) << i;
    EXPECT_NEAR(a.column, b.column, 0.01) << i;
    EXPECT_NEAR(a.column, x, 0.05) << i;
  }
  // Only the first frame needed the whole frame: the prediction kept the spot in the window.
  EXPECT_EQ(windowed.stats().full_searches, 1u);
  EXPECT_EQ(windowed.stats().roi_hits, 119u);
  EXPECT_EQ(whole.stats().roi_hits, 0u);
  // A jump far outside the predicted window: found by the whole-frame search.
  const LedFix jump = windowed.track(spot_frame(s, 400.2, 400.2, 30.5, 9), 2.0);
  ASSERT_EQ(jump.status, LedStatus::found);
  EXPECT_TRUE(jump.full_search);
  EXPECT_NEAR(jump.column, 400.2, 0.05);
  EXPECT_EQ(windowed.stats().full_searches, 2u);
}

TEST(LedTracker, TheWindowIsCentredOnThePredictionFromPositionAndVelocity) {
  const Scene s;
  LedTracker tracker;
  ASSERT_EQ(tracker.track(spot_frame(s, 100, 100, 32, 1), 0.0).status, LedStatus::found);
  ASSERT_EQ(tracker.track(spot_frame(s, 110, 110, 32, 2), 0.01).status, LedStatus::found);
  // 1000 px/s: at t = 0.02 the spot is expected at 120.
  const cv::Rect w = tracker.predicted_window({430, 64}, 0.02);
  EXPECT_EQ(w.width, 100);
  EXPECT_EQ(w.height, 20);
  EXPECT_NEAR(w.x + w.width / 2.0, 120.0, 1.0);
  EXPECT_NEAR(w.y + w.height / 2.0, 32.0, 1.0);
  // Clamped into the frame near its edge, and none when the last fix is too old.
  EXPECT_EQ(tracker.predicted_window({430, 64}, 0.35).area(), 0);
}

TEST(LedTracker, ASpotCutByTheWindowEdgeIsMeasuredInTheWholeFrame) {
  const Scene s;
  LedTracker tracker;
  ASSERT_EQ(tracker.track(spot_frame(s, 200, 200, 32, 1), 0.0).status, LedStatus::found);
  // The window is [150, 250): a spot at 248.6 reaches past its right edge and must not be cut.
  const LedFix fix = tracker.track(spot_frame(s, 248.6, 248.6, 32, 2), 0.016);
  ASSERT_EQ(fix.status, LedStatus::found);
  EXPECT_TRUE(fix.full_search);
  EXPECT_NEAR(fix.column, 248.6, 0.05);
}

TEST(LedTracker, PlacesTheSpotWithinABlurredStreakByItsHeading) {
  const Scene s;
  LedTrackerParams p;
  LedTracker mid(p);
  p.streak_anchor = 1.0;  // the frame's time at the end of the exposure
  LedTracker lead(p);
  const double exposure = 0.016, v = 1000.0;  // px/s: a 16 px streak
  {
    LedTracker first(p);
    ASSERT_EQ(first.track(spot_frame(s, 100, 116, 32, 1), 0.0).status, LedStatus::found);
    const LedFix again = first.track(spot_frame(s, 100, 116, 32, 2), 0.0);
    EXPECT_EQ(again.heading, 0);  // no time between the fixes: no velocity, no heading
    EXPECT_FALSE(again.column_rate.has_value());
    EXPECT_NEAR(again.column, 108, 0.1);  // without a heading: the middle, whatever the anchor
  }
  // Moving forward: frames at 0 and 1/60 s, streaks centred at 150 and 150 + v/60.
  const double t1 = 1.0 / 60, c0 = 150, c1 = 150 + v * t1;
  const cv::Mat f0 = spot_frame(s, c0 - v * exposure / 2, c0 + v * exposure / 2, 32, 3);
  const cv::Mat f1 = spot_frame(s, c1 - v * exposure / 2, c1 + v * exposure / 2, 32, 4);
  ASSERT_EQ(mid.track(f0, 0).status, LedStatus::found);
  ASSERT_EQ(lead.track(f0, 0).status, LedStatus::found);
  const LedFix m = mid.track(f1, t1), l = lead.track(f1, t1);
  ASSERT_EQ(m.status, LedStatus::found);
  EXPECT_EQ(m.heading, 1);
  EXPECT_NEAR(m.column, c1, 0.1);  // the middle of the streak is the mid-exposure position
  // The floored weights trim the streak's ends: its length (and the rate) reads about 15 % short.
  EXPECT_NEAR(m.streak_length, v * exposure, 0.2 * v * exposure);
  ASSERT_TRUE(m.column_rate.has_value());
  EXPECT_NEAR(*m.column_rate, v, 0.2 * v);
  EXPECT_NEAR(l.column, c1 + v * exposure / 2, 2.0);  // the leading end
  // Moving backwards: the heading and the rate change sign, the leading end is the left one.
  LedTracker back(p);
  ASSERT_EQ(back.track(f1, 0).status, LedStatus::found);
  const LedFix b = back.track(f0, t1);
  ASSERT_EQ(b.status, LedStatus::found);
  EXPECT_EQ(b.heading, -1);
  EXPECT_LT(*b.column_rate, 0);
  EXPECT_NEAR(b.column, c0 - v * exposure / 2, 2.0);
}

TEST(LedTracker, BadFramesAreCountedNotMeasured) {
  LedTracker tracker;
  EXPECT_EQ(tracker.track(cv::Mat(), 0).status, LedStatus::bad_image);
  EXPECT_EQ(tracker.track(cv::Mat(64, 430, CV_16U, cv::Scalar(100)), 0).status, LedStatus::bad_image);
  EXPECT_EQ(tracker.track(cv::Mat(64, 430, CV_8UC3, cv::Scalar(100, 100, 100)), 0).status, LedStatus::bad_image);
  EXPECT_EQ(tracker.track(cv::Mat(64, 430, CV_32F, cv::Scalar(100)), 0).status, LedStatus::bad_image);
  EXPECT_EQ(tracker.track(spot_frame(Scene{}, 100, 100, 32, 1), std::nan("")).status, LedStatus::bad_image);
  EXPECT_EQ(tracker.stats().bad_images, 5u);
  // Frames smaller than the window and than the opening's square still work or miss cleanly.
  EXPECT_EQ(tracker.track(cv::Mat(5, 5, CV_8U, cv::Scalar(12)), 1).status, LedStatus::no_spot);
  Scene small;
  small.width = 40;
  small.height = 16;
  const LedFix fix = tracker.track(spot_frame(small, 20.3, 20.3, 8.0, 2), 2);
  ASSERT_EQ(fix.status, LedStatus::found);
  EXPECT_NEAR(fix.column, 20.3, 0.1);
}

TEST(LedTracker, FindsTheSpotInAFull640x480Frame) {
  Scene s;
  s.width = 640;
  s.height = 480;
  LedTracker tracker;
  const LedFix fix = tracker.track(spot_frame(s, 427.4, 427.4, 211.6, 5), 0);  // section 3.2.6's example
  ASSERT_EQ(fix.status, LedStatus::found);
  EXPECT_NEAR(fix.column, 427.4, 0.05);
  EXPECT_NEAR(fix.row, 211.6, 0.05);
}

TEST(LedTracker, ReadsTheRigCamerasSpotAtItsColumn) {
  tipcast::rig::LedCameraParams cp;
  tipcast::rig::LedCamera cam(cp, 42);
  LedTracker tracker;
  double worst = 0;
  for (int i = 0; i < 100; ++i) {
    const double w = 0.07 * std::sin(0.37 * i);  // still during each exposure
    const std::vector<double> ws(cam.next().blur_times.size(), w);
    const double t = tipcast::time_to_seconds(cam.next().mid);
    const LedFix fix = tracker.track(cam.render(ws), t);
    cam.advance();
    ASSERT_EQ(fix.status, LedStatus::found) << i;
    worst = std::max(worst, std::abs(fix.column - cam.column(w)));
  }
  EXPECT_LT(worst, 0.05);  // 0.02 mm at the tip
}

TEST(RestColumnLearner, LearnsTheMeanOfTheFirstStillRun) {
  RestColumnLearner learner(30, 0.5);
  for (int i = 0; i < 20; ++i) EXPECT_FALSE(learner.add(200.0 + 3 * i));  // moving
  std::optional<double> rest;
  for (int i = 0; i < 29; ++i) EXPECT_FALSE(learner.add(215.0 + 0.1 * ((i % 3) - 1)));
  rest = learner.add(215.0);
  ASSERT_TRUE(rest);
  EXPECT_NEAR(*rest, 215.0, 0.05);
  EXPECT_EQ(*learner.add(100.0), *rest);  // learned once, kept
}

TEST(RestColumnLearner, AMissRestartsTheRun) {
  RestColumnLearner learner(10, 0.5);
  for (int i = 0; i < 9; ++i) EXPECT_FALSE(learner.add(215.0));
  learner.miss();
  for (int i = 0; i < 9; ++i) EXPECT_FALSE(learner.add(215.0));
  EXPECT_TRUE(learner.add(215.0));
}

TEST(LedTracker, ASpotCutByTheFramesEdgeIsAMissNotABiasedFix) {
  const Scene s;
  LedTracker tracker;
  EXPECT_EQ(tracker.track(spot_frame(s, 1.0, 1.0, 32, 1), 0).status, LedStatus::no_spot);
  EXPECT_EQ(tracker.track(spot_frame(s, 428.5, 428.5, 32, 2), 0.02).status, LedStatus::no_spot);
  const LedFix inside = tracker.track(spot_frame(s, 8.0, 8.0, 32, 3), 0.04);  // clear of the edge
  ASSERT_EQ(inside.status, LedStatus::found);
  EXPECT_NEAR(inside.column, 8.0, 0.05);
}

TEST(LedTracker, ADottedStreakFromTheRigsSampledExposureStaysOneSpot) {
  // rig.mflm's camera draws a moving LED at 8 instants of the 16 ms exposure: at 1 m/s the
  // dots lie 5 px apart and would split into separate components without the row closing.
  tipcast::rig::LedCamera cam(tipcast::rig::LedCameraParams{}, 8);
  LedTracker tracker;
  for (int i = 0; i < 20; ++i) {
    const auto& f = cam.next();
    const double v = (i % 2 ? 1.0 : -1.0), w0 = 0.02 * std::sin(0.5 * i);
    std::vector<double> ws;
    for (auto t : f.blur_times) ws.push_back(w0 + v * tipcast::time_to_seconds(t - f.mid));
    const LedFix fix = tracker.track(cam.render(ws), tipcast::time_to_seconds(f.mid));
    cam.advance();
    ASSERT_EQ(fix.status, LedStatus::found) << i;
    // The dots stand only 4-10 grey levels above the threshold, so noise moves the weighted
    // centre by up to about a pixel (0.4 mm at the tip, 3 % of the 36 px streak).
    EXPECT_NEAR(fix.column, cam.column(w0), 1.2) << i;
  }
}
