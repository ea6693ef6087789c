// pipelines/live/mflm.yaml, the hardware version of default.yaml: it validates without the
// hardware, refuses the fast clock before anything starts, and without devices fails (exit
// 1) naming each missing one, or runs to its end with --allow-missing-devices.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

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
  // A configuration error at each device node's kind:, and nothing starts.
  const auto r = run_tipcast({"run", live_pipeline(), "--fast", "--duration", "2", "--no-server", "--quiet"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const std::string text = tipcast_test::read_file(live_pipeline());
  for (const char* node : {"motor", "adc", "camera", "webcam"}) {
    const auto key = text.find("\n  " + std::string(node) + ":\n");
    ASSERT_NE(key, std::string::npos) << node;
    const auto kind = text.find("kind: ", key) + 6;
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(kind), '\n'));
    const int column = static_cast<int>(kind - text.rfind('\n', kind));
    const std::string where = live_pipeline() + ":" + std::to_string(line) + ":" + std::to_string(column) + ": error: node '" +
                              node + "' (";
    EXPECT_NE(r.err.find(where), std::string::npos) << where << "\n" << r.err;
  }
  EXPECT_NE(r.err.find("needs the realtime clock"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("cannot open"), std::string::npos) << "no device was touched\n" << r.err;
}

std::vector<std::string> without_devices(const tipcast_test::TempDir& dir) {
  return {"run", live_pipeline(), "--duration", "1", "--no-server", "--quiet", "--set",
          "args.arduino=" + (dir / "no_arduino").string(), "--set", "args.adc=" + (dir / "no_adc").string(),
          "--set", "args.camera=/dev/video96", "--set", "args.webcam=/dev/video95", "--record", (dir / "rec").string()};
}

TEST(DevicesLivePipeline, RunsWithoutDevicesAndSaysWhichAreMissing) {
  tipcast_test::TempDir dir;
  const auto r = run_tipcast(without_devices(dir));
  // Ran with nothing connected: exit 1, naming every device, each reason on the console.
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("device nodes never opened their devices: motor (devices.arduino_motor), adc (devices.serial_adc), "
                       "camera (devices.camera), webcam (devices.camera)"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("motor: cannot open " + (dir / "no_arduino").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("adc: cannot open " + (dir / "no_adc").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("camera: cannot open /dev/video96"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("webcam: cannot open /dev/video95"), std::string::npos) << r.err;
  const std::string events = tipcast_test::read_file(dir / "rec/runtime.events.csv");
  EXPECT_NE(events.find("motor: cannot open " + (dir / "no_arduino").string()), std::string::npos) << events;
  EXPECT_NE(events.find("adc: cannot open " + (dir / "no_adc").string()), std::string::npos) << events;
  EXPECT_NE(events.find("camera: cannot open /dev/video96"), std::string::npos) << events;
  EXPECT_NE(events.find("webcam: cannot open /dev/video95"), std::string::npos) << events;
}

TEST(DevicesLivePipeline, AllowMissingDevicesRunsToTheEnd) {
  tipcast_test::TempDir dir;
  auto args = without_devices(dir);
  args.push_back("--allow-missing-devices");
  args.push_back("--summary-json");
  args.push_back((dir / "summary.json").string());
  const auto r = run_tipcast(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("motor: cannot open " + (dir / "no_arduino").string()), std::string::npos) << r.err;
  const std::string summary = tipcast_test::read_file(dir / "summary.json");
  EXPECT_NE(summary.find("\"devices_never_opened\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"webcam\""), std::string::npos) << summary;
}

}  // namespace
