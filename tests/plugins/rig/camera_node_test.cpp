// rig.mflm's camera output through the binary: recorded frames, their timing, the spot.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <sstream>

#include "test_support.hpp"

using tipcast_test::run_tipcast;
using tipcast_test::TempDir;

TEST(RigCameraNode, RecordsFramesAtTheThesisRateWithLagAndTheSpotWhereTheTipIs) {
  TempDir dir;
  const auto pipeline = (tipcast_test::source_dir() / "pipelines/rig_only.yaml").string();
  const auto r = run_tipcast({"run", pipeline, "--duration", "3", "--record", (dir / "rec").string(), "--quiet", "--no-server"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream csv(tipcast_test::read_file(dir / "rec/rig.camera.csv"));
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line, "t,t_avail,file");
  int frames = 0;
  double lag_sum = 0.0, last_t = -1.0;
  std::string first_file;
  while (std::getline(csv, line)) {
    std::istringstream row(line);
    std::string t, avail, file;
    std::getline(row, t, ',');
    std::getline(row, avail, ',');
    std::getline(row, file, ',');
    const double ts = std::stod(t), ta = std::stod(avail);
    EXPECT_GT(ts, last_t);
    last_t = ts;
    lag_sum += ta - ts;
    if (first_file.empty()) first_file = file;
    ++frames;
  }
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
