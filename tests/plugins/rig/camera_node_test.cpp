// rig.mflm's camera output through the binary: recorded frames, their timing, the spot.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "test_support.hpp"

using tipcast_test::run_tipcast;
using tipcast_test::TempDir;

TEST(RigCameraNode, RecordsFramesAtTheThesisRateWithLagAndTheSpotWhereTheTipIs) {
  TempDir dir;
  const auto pipeline = (tipcast_test::source_dir() / "pipelines/rig_only.yaml").string();
  const auto r = run_tipcast({"run", pipeline, "--duration", "3", "--record", (dir / "rec").string(), "--quiet", "--no-server"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = tipcast_test::read_frame_index(dir / "rec/rig.camera.csv");
  int frames = 0;
  double lag_sum = 0.0, last_t = -1.0;
  for (const auto& f : rows) {
    EXPECT_GT(f.t, last_t);
    last_t = f.t;
    lag_sum += f.t_avail - f.t;
    ++frames;
  }
  ASSERT_GT(frames, 0);
  const std::string first_file = rows.front().file;
  // 3 s at 57-60 fps, a few frames lost; the last frames' arrival lies beyond the run.
  EXPECT_GE(frames, 160);
  EXPECT_LE(frames, 180);
  EXPECT_NEAR(lag_sum / frames, 0.097, 0.01);
  // Before the step (t < 1 s) the beam is still: the spot is at x_rest = 215 px.
  const cv::Mat frame = cv::imread((dir / "rec" / first_file).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(frame.type(), CV_8U);
  ASSERT_EQ(frame.cols, 430);
  cv::Mat lit;
  cv::threshold(frame, lit, 30, 0, cv::THRESH_TOZERO);
  const cv::Moments m = cv::moments(lit);
  ASSERT_GT(m.m00, 0.0);
  EXPECT_NEAR(m.m10 / m.m00, 215.0, 0.2);
}
