// faults.camera and faults.accel fed by test.sequence: each fault does exactly what its
// parameters say, to the message, counts it, and a run is repeated exactly by its seed.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>

#include "harness.hpp"

namespace {

using namespace tipcast;
using tipcast_test::Observed;
using tipcast_test::run_pipeline;
const auto list = tipcast_test::yaml_list;

/// 100 scalar "frames" at 100 Hz (value = index), 0.1 s late, through faults.camera.
std::string camera_pipeline(const std::string& params, int seed = 1) {
  std::ostringstream y;
  y << "name: camera_faults\nclock: fast\nduration: 2\nseed: " << seed << "\nnodes:\n"
    << "  cam: {kind: test.sequence, params: {type: scalar, t: " << list(100, [](int i) { return i * 0.01; })
    << ", t_avail: " << list(100, [](int i) { return i * 0.01 + 0.1; }) << ", value: " << list(100, [](int i) { return i; })
    << "}}\n"
    << "  faults: {kind: faults.camera, params: {type: scalar" << (params.empty() ? "" : ", ") << params
    << "}, inputs: {in: cam/out}}\n";
  return y.str();
}

/// 1000 vector3 samples at 1 kHz, x = i, y = 2 i, z = 3 i, through faults.accel.
std::string accel_pipeline(const std::string& params) {
  std::ostringstream y;
  y << "name: accel_faults\nclock: fast\nduration: 2\nnodes:\n"
    << "  acc: {kind: test.sequence, params: {type: vector3, t: " << list(1000, [](int i) { return i * 1e-3; })
    << ", value: " << list(1000, [](int i) { return i; }) << "}}\n"
    << "  faults: {kind: faults.accel, params: {" << params << "}, inputs: {in: acc/out}}\n";
  return y.str();
}

std::vector<double> values(const Observed& o) { return tipcast_test::scalar_values(o.topic("faults/out")); }

bool has_event(const Observed& o, const std::string& words) {
  for (const auto& e : o.events) {
    if (e.find(words) != std::string::npos) return true;
  }
  return false;
}

TEST(FaultsCamera, NoFaultsPassesEverythingThrough) {
  const Observed o = run_pipeline(camera_pipeline(""));
  const auto& out = o.topic("faults/out");
  ASSERT_EQ(out.size(), 100u);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(out[i].as<Scalar>().value, i);
    EXPECT_EQ(out[i].t, tipcast_test::ns(i * 0.01));
    EXPECT_EQ(out[i].t_avail, tipcast_test::ns(i * 0.01 + 0.1));
  }
  EXPECT_EQ(o.node("faults").dropped, 0u);
}

TEST(FaultsCamera, OutageWithholdsTheWindowAndSaysSo) {
  const Observed o = run_pipeline(camera_pipeline("outage_start: 0.2, outage_duration: 0.3"));
  const auto v = values(o);
  ASSERT_EQ(v.size(), 70u);  // frames 20..49 withheld
  EXPECT_EQ(v[19], 19);
  EXPECT_EQ(v[20], 50);
  EXPECT_EQ(o.node("faults").dropped, 30u);
  EXPECT_TRUE(has_event(o, "outage from t=0.2"));
  EXPECT_TRUE(has_event(o, "30 frames withheld"));
}

TEST(FaultsCamera, LagJumpDelaysFramesFromItsTime) {
  const Observed o = run_pipeline(camera_pipeline("lag_jump_at: 0.5, lag_jump: 0.1"));
  const auto& out = o.topic("faults/out");
  ASSERT_EQ(out.size(), 100u);
  for (const auto& m : out) {
    const double lag = time_to_seconds(m.t_avail - m.t);
    EXPECT_NEAR(lag, m.t < tipcast_test::ns(0.5) ? 0.1 : 0.2, 1e-9);
  }
  EXPECT_TRUE(has_event(o, "lag jump at t=0.5"));
}

TEST(FaultsCamera, DisorderAndDuplicatesAreSeededAndCounted) {
  const std::string p = "disorder: 0.2, duplicate: 0.1, disorder_from: 0.1, disorder_until: 0.9";
  const Observed a = run_pipeline(camera_pipeline(p)), b = run_pipeline(camera_pipeline(p)),
                 c = run_pipeline(camera_pipeline(p, 2));
  EXPECT_EQ(values(a), values(b)) << "same seed, same faults";
  EXPECT_NE(values(a), values(c)) << "another seed, other faults";
  const auto v = values(a);
  int swaps = 0, dups = 0;
  std::vector<int> seen(100, 0);
  for (std::size_t i = 0; i < v.size(); ++i) {
    ++seen[static_cast<int>(v[i])];
    if (i > 0 && v[i] < v[i - 1]) ++swaps;
    if (i > 0 && v[i] == v[i - 1]) ++dups;
  }
  for (int k = 0; k < 100; ++k) EXPECT_GE(seen[k], 1) << "frame " << k << " lost";
  EXPECT_GT(swaps, 5);
  EXPECT_GT(dups, 2);
  EXPECT_EQ(static_cast<int>(v.size()), 100 + dups);
  // Outside the window the order is untouched.
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (v[i] < 10 || v[i - 1] >= 91) {
      EXPECT_GE(v[i], v[i - 1]);
    }
  }
  // Delivery order is time order: a reordered frame is delivered with the one that overtook it.
  const auto& out = a.topic("faults/out");
  for (std::size_t i = 1; i < out.size(); ++i) EXPECT_GE(out[i].t_avail, out[i - 1].t_avail);
  std::ostringstream tally;
  tally << swaps << " reordered, " << dups << " duplicated";
  EXPECT_TRUE(has_event(a, tally.str())) << tally.str();
}

TEST(FaultsAccel, SaturationClipsEveryAxis) {
  const Observed o = run_pipeline(accel_pipeline("limit: 600"));
  const auto& out = o.topic("faults/out");
  ASSERT_EQ(out.size(), 1000u);
  for (int i = 0; i < 1000; ++i) {
    const auto& v = out[i].as<Vector3>();
    EXPECT_EQ(v.x, std::min(i, 600));
    EXPECT_EQ(v.y, std::min(2 * i, 600));
    EXPECT_EQ(v.z, std::min(3 * i, 600));
  }
  EXPECT_TRUE(has_event(o, "saturating xyz at +-600"));
}

TEST(FaultsAccel, ANanBurstIsRefusedByTheRuntimeAndCounted) {
  const Observed o = run_pipeline(accel_pipeline("nan_start: 0.5, nan_count: 25"));
  const auto& out = o.topic("faults/out");
  ASSERT_EQ(out.size(), 975u);
  for (const auto& m : out) EXPECT_TRUE(std::isfinite(m.as<Vector3>().x));
  EXPECT_EQ(out[499].as<Vector3>().x, 499);
  EXPECT_EQ(out[500].as<Vector3>().x, 525);
  EXPECT_EQ(o.node("faults").rejected_nonfinite, 25u);
  EXPECT_TRUE(has_event(o, "NaN burst over at t=0.525"));
}

TEST(FaultsAccel, AStuckAxisHoldsItsLastValue) {
  const Observed o = run_pipeline(accel_pipeline("stuck_axis: y, stuck_start: 0.3, stuck_duration: 0.2"));
  const auto& out = o.topic("faults/out");
  ASSERT_EQ(out.size(), 1000u);
  for (int i = 0; i < 1000; ++i) {
    const auto& v = out[i].as<Vector3>();
    EXPECT_EQ(v.x, i);
    EXPECT_EQ(v.y, i >= 300 && i < 500 ? 2 * 299 : 2 * i) << i;
  }
  EXPECT_TRUE(has_event(o, "free again at t=0.5"));
  EXPECT_TRUE(has_event(o, "200 stuck samples"));
}

TEST(FaultsAccel, DecimationDividesTheRate) {
  const Observed o = run_pipeline(accel_pipeline("decimate: 4, decimate_from: 0.6"));
  const auto& out = o.topic("faults/out");
  ASSERT_EQ(out.size(), 600u + 100u);
  EXPECT_EQ(out[600].as<Vector3>().x, 600);
  EXPECT_EQ(out[601].as<Vector3>().x, 604);
  EXPECT_EQ(o.node("faults").dropped, 300u);
}

TEST(FaultsAccel, BackwardsTimestamps) {
  const Observed o = run_pipeline(accel_pipeline("backwards_at: 0.2, backwards_count: 3, backwards_step: 0.005"));
  const auto& out = o.topic("faults/out");
  ASSERT_EQ(out.size(), 1000u);
  for (int i = 0; i < 1000; ++i) {
    const double expected = i * 1e-3 - (i >= 200 && i < 203 ? 0.005 : 0.0);
    EXPECT_NEAR(time_to_seconds(out[i].t), expected, 2e-9) << i;
  }
  EXPECT_LT(out[200].t, out[199].t);
  EXPECT_TRUE(has_event(o, "in order again at t=0.203"));
}

}  // namespace
