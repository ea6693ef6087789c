// fusion.ekf in pipelines fed by test.sequence: what each EKF type does while no fresh
// camera frame arrives (section 5.2.1), switching `type` mid-run, and the fault cases
// (camera outage, duplicated and out-of-order frames).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <sstream>
#include <string>

#include "harness.hpp"

namespace {

using namespace tipcast;
using tipcast_test::Observed;
using tipcast_test::run_pipeline;
const auto list = tipcast_test::yaml_list;

struct Scenario {
  double duration = 2.0;
  double camera_until = 1.0;  ///< frames (60 Hz, 0.1 s late) captured before this time
  double camera_from = 0.0;
  std::function<double(double)> camera = [](double) { return 0.01; };
  double model = 0.0;
  int type = 4;
  std::string extra_camera;  ///< replaces the generated camera rows when given
  std::string extrapolate = "10";  ///< types 2, 3: D.14's unlimited extrapolation; empty: the node's default
};

std::string pipeline(const Scenario& s) {
  const int accel_n = static_cast<int>(s.duration * 1000) + 1;  // 1 kHz is plenty here
  std::vector<double> ct;
  for (double t = s.camera_from; t < s.camera_until; t += 1.0 / 60) ct.push_back(t);
  const int cn = static_cast<int>(ct.size());
  std::string camera = s.extra_camera;
  if (camera.empty()) {
    camera = "{type: scalar, t: " + list(cn, [&](int i) { return ct[i]; }) +
             ", t_avail: " + list(cn, [&](int i) { return ct[i] + 0.097; }) +
             ", value: " + list(cn, [&](int i) { return s.camera(ct[i]); }) + "}";
  }
  const int mn = static_cast<int>(s.duration * 100) + 1;
  std::ostringstream y;
  y << "name: ekf_test\nclock: fast\nduration: " << s.duration << "\nseed: 1\nnodes:\n"
    << "  acc: {kind: test.sequence, params: {type: vector3, t: " << list(accel_n, [](int i) { return i * 1e-3; })
    << ", value: " << list(accel_n, [](int) { return 0.0; }) << "}}\n"
    << "  cam: {kind: test.sequence, params: " << camera << "}\n"
    << "  mod: {kind: test.sequence, params: {type: scalar, t: " << list(mn, [](int i) { return i * 0.01; })
    << ", value: " << list(mn, [&](int) { return s.model; }) << "}}\n"
    << "  fusion:\n    kind: fusion.ekf\n    params: {type: " << s.type << ", camera_noise: 1.2e-3, fill_noise: 1.2e-3"
    << (s.extrapolate.empty() ? "" : ", extrapolate: " + s.extrapolate) << "}\n"
    << "    inputs: {accel: acc/out, camera: cam/out, model: mod/out}\n";
  return y.str();
}

/// The estimate nearest to time t.
const Estimate& estimate_at(const Observed& o, double t) {
  const auto& msgs = o.topic("fusion/estimate");
  const Message* best = &msgs.front();
  for (const auto& m : msgs) {
    if (std::abs(time_to_seconds(m.t) - t) < std::abs(time_to_seconds(best->t) - t)) best = &m;
  }
  return best->as<Estimate>();
}

TEST(FusionEkfNode, EachTypeFillsTheCameraGapAsSection521Defines) {
  // The camera sees a ramp 0.01 + 0.01 t until 1 s, then nothing; the model says -0.01.
  const auto ramp = [](double t) { return 0.01 + 0.01 * t; };
  std::map<int, double> at_end;
  for (int type = 1; type <= 5; ++type) {
    Scenario s;
    s.type = type;
    s.camera = ramp;
    s.model = -0.01;
    const Observed o = run_pipeline(pipeline(s));
    at_end[type] = estimate_at(o, 1.95).value;
    std::printf("type %d: w(1.0) %.5f, w(1.95) %.5f\n", type, estimate_at(o, 1.0).value, at_end[type]);
    const double w = estimate_at(o, 0.95).value;
    // Frames come 0.1 s late, fills every step: with one fill per frame period weighing what
    // a frame does, types 2 and 4 follow their fills even while frames arrive.
    if (type == 4) {
      EXPECT_NEAR(w, -0.01, 2e-3);
    } else if (type == 2) {
      EXPECT_NEAR(w, 0.5 * (ramp(0.95) - 0.01), 2e-3);
    } else {
      EXPECT_NEAR(w, ramp(0.95), 1.5e-3) << "type " << type << " tracks the camera";
    }
  }
  const double last_frame = ramp(1.0 - 1.0 / 60), extrapolated = ramp(1.95);
  EXPECT_NEAR(at_end[1], last_frame, 2e-3);                     // previous camera data
  EXPECT_NEAR(at_end[2], 0.5 * (extrapolated - 0.01), 2e-3);    // extrapolation with the model
  EXPECT_NEAR(at_end[3], extrapolated, 2e-3);                   // extrapolation
  EXPECT_NEAR(at_end[4], -0.01, 2e-3);                          // the model in place of the camera
  EXPECT_NEAR(at_end[5], extrapolated, 3e-3);                   // accelerometer only: keeps its rate
  EXPECT_GT(std::abs(at_end[1] - at_end[3]), 5e-3);             // the types really differ
}

// Through a camera silence, types 2 and 3 extrapolate the camera only `extrapolate` (0.15 s)
// past the newest frame: then type 2 fills with the model alone, and type 3 with nothing,
// running on like type 5 (the accelerometer alone) instead of after a parabola.
TEST(FusionEkfNode, CameraExtrapolationStopsShortOfAnOutage) {
  // The camera sees a parabola bending up until 1 s; the model says 0.
  const auto bend = [](double t) { return 0.01 * t * t; };
  std::map<int, double> at_end;
  for (int type : {2, 3, 5}) {
    Scenario s;
    s.type = type;
    s.camera = bend;
    s.extrapolate.clear();
    at_end[type] = estimate_at(run_pipeline(pipeline(s)), 1.95).value;
  }
  EXPECT_NEAR(at_end[2], 0.0, 1.5e-3) << "the model alone";
  EXPECT_NEAR(at_end[3], at_end[5], 4e-3) << "as the accelerometer alone, after 0.15 s of extrapolation";
  EXPECT_LT(at_end[3], bend(1.95) - 5e-3) << "not the parabola run on";
  EXPECT_LT(std::abs(at_end[3] - at_end[5]), std::abs(at_end[3] - bend(1.95)));
}

TEST(FusionEkfNode, SwitchingTypeMidRunIsContinuousAndAnnounced) {
  Scenario s;
  s.camera_until = 3.0;
  s.duration = 3.0;
  s.model = 0.01;  // a steady signal every source agrees on
  bool switched = false;
  const Observed o = run_pipeline(pipeline(s), [&](Runtime& rt, const Topic&, const Message& m) {
    if (!switched && m.t >= seconds_to_time(1.5)) {
      switched = true;
      EXPECT_FALSE(rt.set_parameter("fusion", "type", ParamValue{std::int64_t{3}}).has_value());
    }
  });
  const auto& msgs = o.topic("fusion/estimate");
  double biggest_step = 0;
  for (std::size_t i = 1; i < msgs.size(); ++i) {
    if (msgs[i].t > seconds_to_time(1.0))
      biggest_step = std::max(biggest_step, std::abs(msgs[i].as<Estimate>().value - msgs[i - 1].as<Estimate>().value));
  }
  EXPECT_LT(biggest_step, 1e-5);
  bool announced = false;
  for (const auto& e : o.events) announced |= e.find("fusion type 4 -> 3") != std::string::npos;
  EXPECT_TRUE(announced);
}

TEST(FusionEkfNode, ACameraOutageIsReportedTheVarianceGrowsAndTheEstimateRecovers) {
  Scenario s;
  s.type = 5;
  s.duration = 6.0;
  s.camera_until = 6.0;
  // Frames at 60 Hz except a 3 s outage from 1.5 s.
  std::vector<double> ct;
  for (double t = 0; t < 6.0; t += 1.0 / 60) {
    if (t < 1.5 || t >= 4.5) ct.push_back(t);
  }
  const int n = static_cast<int>(ct.size());
  s.extra_camera = "{type: scalar, t: " + list(n, [&](int i) { return ct[i]; }) +
                   ", t_avail: " + list(n, [&](int i) { return ct[i] + 0.097; }) + ", value: " + list(n, [](int) { return 0.01; }) + "}";
  const Observed o = run_pipeline(pipeline(s));
  EXPECT_GT(estimate_at(o, 4.5).variance, 100 * estimate_at(o, 1.4).variance);
  EXPECT_NEAR(estimate_at(o, 5.5).value, 0.01, 1e-3);
  for (const auto& m : o.topic("fusion/estimate")) ASSERT_TRUE(std::isfinite(m.as<Estimate>().value));
  bool outage = false, back = false;
  for (const auto& e : o.events) {
    outage |= e.find("camera outage") != std::string::npos;
    back |= e.find("camera back") != std::string::npos;
  }
  EXPECT_TRUE(outage);
  EXPECT_TRUE(back);
}

TEST(FusionEkfNode, DuplicatedFramesAreDroppedAndCountedOutOfOrderOnesApplied) {
  Scenario s;
  s.type = 5;
  // Frames at 0.1 .. 0.9 s; the one captured at 0.5 s comes twice, the 0.6 one before the 0.5 one.
  s.extra_camera =
      "{type: scalar, t: [0.1, 0.2, 0.3, 0.4, 0.6, 0.5, 0.5, 0.7, 0.8, 0.9],"
      " t_avail: [0.2, 0.3, 0.4, 0.5, 0.6, 0.61, 0.62, 0.8, 0.9, 1.0],"
      " value: [0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01]}";
  const Observed o = run_pipeline(pipeline(s));
  EXPECT_EQ(o.node("fusion").dropped, 1u);
  EXPECT_NEAR(estimate_at(o, 1.0).value, 0.01, 1e-3);
}

}  // namespace
