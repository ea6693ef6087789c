// What fusion.ekf and fusion.kf say about input they wait for, drop or cannot use (issue 16,
// item 4): each cause once, as a warning (an event attributed to the node and a count in its
// `warnings`), the drops in `dropped`.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "harness.hpp"

namespace {

using tipcast_test::Observed;
using tipcast_test::run_pipeline;
using tipcast_test::yaml_list;

/// Every event, one a line, for failure messages.
std::string all_events(const Observed& o) {
  std::string out;
  for (const auto& e : o.events) out += e + "\n";
  return out;
}

using tipcast_test::events_with;

/// 2 s of accelerometer at 1 kHz and platform velocity at 100 Hz, a camera that publishes
/// `camera` (a test.sequence's params), no model.
std::string ekf_pipeline(int type, const std::string& camera, const std::string& accel_t = {}) {
  const std::string t = accel_t.empty() ? yaml_list(2000, [](int i) { return i * 1e-3; }) : accel_t;
  return "name: ekf_warn\nduration: 2\nnodes:\n"
         "  acc: {kind: test.sequence, params: {type: vector3, t: " + t + ", value: " + yaml_list(2000, [](int) { return 0.0; }) + "}}\n"
         "  vel: {kind: test.sequence, params: {t: " + yaml_list(200, [](int i) { return i * 0.01; }) + ", value: " + yaml_list(200, [](int) { return 0.0; }) + "}}\n"
         "  cam: {kind: test.sequence, params: " + camera + "}\n"
         "  fusion: {kind: fusion.ekf, params: {type: " + std::to_string(type) + "}, inputs: {accel: acc/out, camera: cam/out, velocity: vel/out}}\n";
}

TEST(FusionWarnings, ACameraThatNeverSendsAFrameIsSaidOnce) {
  const Observed o = run_pipeline(ekf_pipeline(3, "{t: [], value: []}"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.topic("fusion/estimate").size(), 2000u) << "the estimate goes on, on the accelerometer alone";
  EXPECT_EQ(events_with(o, "fusion: no camera frame in the first 0.5 s of accelerometer data"), 1);
  EXPECT_EQ(o.node("fusion").warnings, 1u) << all_events(o);
}

TEST(FusionWarnings, TypeFiveExpectsNoCameraAndSaysNothing) {
  const Observed o = run_pipeline(ekf_pipeline(5, "{t: [], value: []}"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.node("fusion").warnings, 0u) << all_events(o);
}

TEST(FusionWarnings, TypeFourWithoutItsModelSaysSoOnceAfterTheOutageTime) {
  const std::string camera = "{t: " + yaml_list(100, [](int i) { return (i + 1) / 60.0; }) + ", value: " + yaml_list(100, [](int) { return 0.0; }) + "}";
  const Observed o = run_pipeline(ekf_pipeline(4, camera));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  // Its input falls back on the encoder velocity's slope (connected); its fill has nothing.
  EXPECT_EQ(events_with(o, "fusion: fusion type 4 has no model input: going without it"), 1);
  EXPECT_EQ(o.node("fusion").warnings, 1u) << all_events(o);
}

TEST(FusionWarnings, AccelerometerSamplesOutOfOrderAreCountedAndSaidOnce) {
  // Samples 500 and 1000 repeat the time of the one before them.
  const std::string t = yaml_list(2000, [](int i) { return (i == 500 || i == 1000 ? i - 1 : i) * 1e-3; });
  const std::string camera = "{t: " + yaml_list(110, [](int i) { return (i + 1) / 60.0; }) + ", value: " + yaml_list(110, [](int) { return 0.0; }) + "}";
  const Observed o = run_pipeline(ekf_pipeline(5, camera, t));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.node("fusion").dropped, 2u);
  EXPECT_EQ(events_with(o, "fusion: accelerometer samples not later than the previous one are dropped"), 1);
  EXPECT_EQ(o.node("fusion").warnings, 1u) << all_events(o);
}

TEST(FusionWarnings, DuplicateCameraFramesAreSaidOnceAndCountedEach) {
  // Frames every 0.1 s to 1.9 s; those captured at 0.2 and 0.3 s come twice.
  std::vector<double> ct;
  for (int i = 1; i < 20; ++i) {
    ct.push_back(i * 0.1);
    if (i == 2 || i == 3) ct.push_back(i * 0.1);
  }
  const int n = static_cast<int>(ct.size());
  const std::string camera = "{t: " + yaml_list(n, [&](int i) { return ct[i]; }) + ", t_avail: " +
                             yaml_list(n, [&](int i) { return ct[i] + 0.1 + 0.001 * i; }) + ", value: " + yaml_list(n, [](int) { return 0.0; }) + "}";
  const Observed o = run_pipeline(ekf_pipeline(5, camera));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.node("fusion").dropped, 2u);
  EXPECT_EQ(events_with(o, "fusion: camera frame dropped (duplicate capture time)"), 1);
  EXPECT_EQ(o.node("fusion").warnings, 1u) << all_events(o);
}

TEST(FusionWarnings, KfDropsInputOutOfOrderCountedAndSaidOnce) {
  const Observed o = run_pipeline(R"(
name: kf_disorder
duration: 1
nodes:
  u: {kind: test.sequence, params: {t: [0.1, 0.2, 0.2, 0.3, 0.25], t_avail: [0.1, 0.2, 0.2, 0.3, 0.3], value: [0, 0, 0, 0, 0]}}
  z: {kind: test.sequence, params: {t: [0.15], value: [0.01]}}
  kf: {kind: fusion.kf, inputs: {input: u/out, z1: z/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.node("kf").dropped, 2u);
  EXPECT_EQ(o.node("kf").warnings, 1u);
  EXPECT_EQ(events_with(o, "kf: input samples not later than the previous one are dropped"), 1);
}

}  // namespace
