// pipelines/live/mflm.yaml, the hardware version of default.yaml: it validates without the
// hardware, refuses the fast clock, and without devices runs, reporting each missing one.
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace {

using tipcast_test::run_tipcast;

std::string live_pipeline() { return (tipcast_test::source_dir() / "pipelines/live/mflm.yaml").string(); }

TEST(DevicesLivePipeline, ValidatesWithoutTheHardware) {
  const auto r = run_tipcast({"validate", live_pipeline()});
  EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto g = run_tipcast({"graph", live_pipeline()});
  ASSERT_EQ(g.exit_code, 0) << g.err;
  for (const char* node : {"motor", "adc", "camera", "webcam", "fusion", "predictor"}) {
    EXPECT_NE(g.out.find(node), std::string::npos) << node;
  }
  EXPECT_EQ(g.out.find("eval"), std::string::npos) << "no truth on the real rig, so no eval node";
}

TEST(DevicesLivePipeline, DevicePathsAreArguments) {
  const auto r = run_tipcast({"validate", live_pipeline(), "--set", "args.arduino=/dev/serial/by-id/usb-Arduino_Uno",
                              "--set", "args.adc=/dev/ttyUSB3", "--set", "args.camera=2"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(DevicesLivePipeline, RefusesTheFastClock) {
  const auto r = run_tipcast({"run", live_pipeline(), "--fast", "--duration", "30", "--no-server", "--quiet"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("needs the realtime clock"), std::string::npos) << r.err;
}

TEST(DevicesLivePipeline, RunsWithoutDevicesAndSaysWhichAreMissing) {
  tipcast_test::TempDir dir;
  const auto r = run_tipcast({"run", live_pipeline(), "--duration", "1", "--no-server", "--quiet", "--set",
                              "args.arduino=" + (dir / "no_arduino").string(), "--set", "args.adc=" + (dir / "no_adc").string(),
                              "--set", "args.camera=/dev/video96", "--set", "args.webcam=/dev/video95", "--record",
                              (dir / "rec").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string events = tipcast_test::read_file(dir / "rec/runtime.events.csv");
  EXPECT_NE(events.find("motor: cannot open " + (dir / "no_arduino").string()), std::string::npos) << events;
  EXPECT_NE(events.find("adc: cannot open " + (dir / "no_adc").string()), std::string::npos) << events;
  EXPECT_NE(events.find("camera: cannot open /dev/video96"), std::string::npos) << events;
  EXPECT_NE(events.find("webcam: cannot open /dev/video95"), std::string::npos) << events;
}

}  // namespace
