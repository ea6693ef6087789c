// devices.camera on a video file the test writes with OpenCV (MJPEG in AVI) holding a
// moving LED spot: every frame arrives, grey, with its presentation time as capture time,
// and the spot (and the vision plugin's LED tracker, when built) is where it was drawn.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "devices_harness.hpp"
#include "test_support.hpp"

namespace {

using devices_test::LiveRun;
using devices_test::Seen;

constexpr int kFrames = 60;
constexpr double kFps = 60.0;

double spot_column(int k) { return 120.0 + 2.75 * k; }

/// Writes the LED video: dark 430 x 64 frames, a Gaussian spot (sigma 2 px) at row 32.
bool write_video(const std::string& file) {
  cv::VideoWriter writer(file, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), kFps, cv::Size(430, 64), true);
  if (!writer.isOpened()) return false;
  for (int k = 0; k < kFrames; ++k) {
    cv::Mat gray(64, 430, CV_8U);
    for (int r = 0; r < 64; ++r) {
      for (int c = 0; c < 430; ++c) {
        const double dx = c - spot_column(k), dy = r - 32.0;
        gray.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(12.0 + 220.0 * std::exp(-(dx * dx + dy * dy) / 8.0));
      }
    }
    cv::Mat bgr;
    cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
    writer.write(bgr);
  }
  return true;
}

double centroid_column(const cv::Mat& image) {
  cv::Mat lit;
  cv::threshold(image, lit, 40, 0, cv::THRESH_TOZERO);
  const cv::Moments m = cv::moments(lit);
  return m.m00 > 0 ? m.m10 / m.m00 : -1.0;
}

bool tracker_available() { return devices_test::registry().find("vision.led_tracker") != nullptr; }

TEST(DevicesCamera, VideoFileFramesTimesAndTheSpotEndToEnd) {
  tipcast_test::TempDir dir;
  const std::string video = (dir / "led.avi").string();
  ASSERT_TRUE(write_video(video)) << "this OpenCV cannot write MJPEG AVI through FFmpeg";
  std::string yaml =
      "name: camera_test\nclock: realtime\nduration: 30\nnodes:\n"
      "  camera:\n    kind: devices.camera\n    params: {device: \"" + video + "\", queue: 64}\n";
  if (tracker_available()) {
    yaml += "  tracker:\n    kind: vision.led_tracker\n    params: {px_per_m: 2602, x_rest: 215}\n"
            "    inputs: {image: camera/image}\n";
  }
  LiveRun run;
  devices_test::run_live(yaml, run, [&](tipcast::Runtime&, const Seen& seen, const std::atomic<bool>& cancel) {
    devices_test::wait_for(
        [&] {
          return seen.count("camera/image") >= static_cast<std::size_t>(kFrames) && seen.any_event_contains("end of") &&
                 (!tracker_available() || seen.count("tracker/column") >= static_cast<std::size_t>(kFrames));
        },
        cancel);
  });
  ASSERT_TRUE(run.result.ok) << run.result.error;
  const auto images = run.seen.topic("camera/image");
  ASSERT_EQ(images.size(), static_cast<std::size_t>(kFrames));
  EXPECT_TRUE(run.seen.any_event_contains("opened " + video));
  for (int k = 0; k < kFrames; ++k) {
    const auto& m = images[k];
    const cv::Mat& image = m.as<tipcast::Image>().mat();
    ASSERT_EQ(image.type(), CV_8U);
    ASSERT_EQ(image.cols, 430);
    ASSERT_EQ(image.rows, 64);
    // Capture time: the file's presentation time after the first frame, exactly k / 60 s.
    EXPECT_NEAR(tipcast::time_to_seconds(m.t - images[0].t), k / kFps, 1e-6) << "frame " << k;
    EXPECT_LE(m.t, m.t_avail);
    EXPECT_NEAR(centroid_column(image), spot_column(k), 0.15) << "frame " << k;
  }
  // Played at its own pace from the start of the run.
  EXPECT_LT(tipcast::time_to_seconds(images[0].t), 1.0);
  if (!tracker_available()) {
    GTEST_SKIP() << "vision.led_tracker is not built: frames and times checked, the tracker not";
  }
  const auto column = run.seen.topic("tracker/column");
  ASSERT_EQ(column.size(), static_cast<std::size_t>(kFrames));
  for (int k = 0; k < kFrames; ++k) {
    EXPECT_EQ(column[k].t, images[k].t);
    EXPECT_NEAR(column[k].as<tipcast::Scalar>().value, spot_column(k), 0.2) << "frame " << k;
  }
  const auto deflection = run.seen.topic("tracker/deflection");
  ASSERT_EQ(deflection.size(), static_cast<std::size_t>(kFrames));
  EXPECT_NEAR(deflection[10].as<tipcast::Scalar>().value, (215.0 - spot_column(10)) / 2602.0, 0.2 / 2602.0);
}

const char* kMissingCamera =
    "name: camera_missing\nclock: realtime\nduration: 1.5\nnodes:\n"
    "  camera:\n    kind: devices.camera\n    params: {device: /dev/video97, reconnect_min: 0.05, reconnect_max: 0.1}\n";

void run_missing_camera(LiveRun& run) {
  devices_test::run_live(kMissingCamera, run, [&](tipcast::Runtime&, const Seen&, const std::atomic<bool>& cancel) {
    devices_test::wait_for([] { return false; }, cancel);  // the whole 1.5 s: several retries
  });
}

TEST(DevicesCamera, MissingCameraIsReportedAndRetried) {
  LiveRun run;
  run_missing_camera(run);
  // A run whose device never opened fails, naming it.
  EXPECT_FALSE(run.result.ok);
  EXPECT_FALSE(run.result.interrupted);
  EXPECT_NE(run.result.error.find("a device node never opened its device: camera (devices.camera)"), std::string::npos)
      << run.result.error;
  EXPECT_EQ(run.result.devices_never_opened, std::vector<std::string>{"camera"});
  EXPECT_TRUE(run.seen.any_event_contains("camera: cannot open /dev/video97: no such device or file"));
  EXPECT_TRUE(run.seen.topic("camera/image").empty());
  // The reason is on the console once, although it was retried many times, and how often it
  // came is said at the end; every time is counted in the node's warnings.
  ASSERT_EQ(run.log.size(), 2u);
  EXPECT_EQ(run.log.front().rfind("camera: cannot open /dev/video97: no such device or file", 0), 0u) << run.log.front();
  const std::string& last = run.log.back();
  EXPECT_EQ(last.rfind(run.log.front() + " (repeated ", 0), 0u) << last;
  const auto in_all = last.rfind(" in all)");
  ASSERT_NE(in_all, std::string::npos) << last;
  const auto comma = last.rfind(", ", in_all);
  const std::uint64_t total = std::stoull(last.substr(comma + 2, in_all - comma - 2));
  EXPECT_GE(total, 3u) << "retried every 0.05-0.1 s for 1.5 s";
  EXPECT_EQ(run.result.nodes.at(0).warnings, total);
  EXPECT_EQ(run.result.warnings, total);
  ASSERT_EQ(run.result.warning_texts.size(), 1u);
  EXPECT_EQ(run.result.warning_texts[0].count, total);
  EXPECT_TRUE(run.result.nodes.at(0).device);
  EXPECT_FALSE(run.result.nodes.at(0).device_opened);
}

TEST(DevicesCamera, MissingCameraIsAllowedWhenAsked) {
  LiveRun run;
  run.allow_missing_devices = true;
  run_missing_camera(run);
  EXPECT_TRUE(run.result.ok) << run.result.error;
  EXPECT_EQ(run.result.devices_never_opened, std::vector<std::string>{"camera"});
  EXPECT_GE(run.result.warnings, 1u);
}

}  // namespace
