// The fault-injection scenarios of pipelines/faults/ (issue 9), each run by the binary
// (`tipcast run FILE --fast --no-server --summary-json S --record DIR`) on the simulated
// rig, seed 1, with their pass criteria:
//
//   - nothing non-finite anywhere downstream: no node but faults.accel (whose NaN burst the
//     runtime refuses) has a rejected_nonfinite, and no node has errors;
//   - the fusion estimate's error against the truth (eval_fusion/error, recorded) stays
//     bounded during the fault window: RMSE and maximum under the bounds stated in each test;
//   - the events say what happened (the fault node's and fusion.ekf's);
//   - it recovers: from a stated time after the fault on, the error's maximum over the next
//     2 s is no worse than a bound derived from the same window of a fault-free run.
//
// The fault-free reference is the same pipeline with its fault switched off by --set.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace {

using namespace tipcast_test;
namespace fs = std::filesystem;
using nlohmann::json;

struct Outcome {
  json summary;
  std::vector<std::vector<double>> error;  // t, value
  std::vector<std::pair<double, std::string>> events;
  std::uint64_t estimates = 0;

  /// RMSE and maximum of the estimate's error (m) over capture times [t0, t1).
  std::pair<double, double> error_in(double t0, double t1) const {
    double sum = 0, worst = 0;
    std::size_t n = 0;
    for (const auto& r : error) {
      if (r[0] < t0 || r[0] >= t1) continue;
      sum += r[1] * r[1];
      worst = std::max(worst, std::abs(r[1]));
      ++n;
    }
    return {n ? std::sqrt(sum / static_cast<double>(n)) : 0.0, worst};
  }
  bool has_event(const std::string& words) const {
    return std::any_of(events.begin(), events.end(), [&](const auto& e) { return e.second.find(words) != std::string::npos; });
  }
  double event_time(const std::string& words) const {
    for (const auto& e : events) {
      if (e.second.find(words) != std::string::npos) return e.first;
    }
    return -1;
  }
  const json& node(const std::string& name) const { return summary["nodes"][name]; }
};

/// Splits "t,text" (text quoted by the CSV writer when it has to be).
std::pair<double, std::string> event_row(const std::string& line) {
  const auto comma = line.find(',');
  std::string text = line.substr(comma + 1);
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"') {
    text = text.substr(1, text.size() - 2);
    std::string unq;
    for (std::size_t i = 0; i < text.size(); ++i) {
      unq += text[i];
      if (text[i] == '"' && i + 1 < text.size() && text[i + 1] == '"') ++i;
    }
    text = unq;
  }
  return {std::stod(line.substr(0, comma)), text};
}

Outcome run(const std::string& pipeline, const std::vector<std::string>& sets = {}) {
  TempDir tmp;
  std::vector<std::string> args = {"run", (source_dir() / "pipelines" / "faults" / (pipeline + ".yaml")).string(),
                                   "--fast", "--no-server", "--quiet", "--summary-json", (tmp / "s.json").string(),
                                   "--record", (tmp / "rec").string()};
  for (const auto& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  const CommandResult r = run_tipcast(args);
  Outcome out;
  EXPECT_EQ(r.exit_code, 0) << pipeline << "\n" << r.err;
  if (r.exit_code != 0) return out;
  out.summary = json::parse(read_file(tmp / "s.json"));
  out.error = read_numeric_csv(tmp / "rec" / "eval_fusion.error.csv");
  const std::string events = read_file(tmp / "rec" / "runtime.events.csv");
  std::size_t start = events.find('\n') + 1;
  while (start < events.size()) {
    const auto nl = events.find('\n', start);
    out.events.push_back(event_row(events.substr(start, nl - start)));
    start = nl + 1;
  }
  for (const auto& row : read_numeric_csv(tmp / "rec" / "fusion.estimate.csv")) {
    for (double v : row) EXPECT_TRUE(std::isfinite(v)) << pipeline << ": a non-finite estimate at t=" << row[0];
    ++out.estimates;
  }
  return out;
}

/// The checks every scenario shares: finite everywhere, the run whole.
void expect_sound(const Outcome& r, const std::string& what, const std::string& nan_node = {}) {
  ASSERT_TRUE(r.summary.is_object()) << what;
  EXPECT_TRUE(r.summary["ok"].get<bool>()) << what << ": " << r.summary["error"];
  EXPECT_EQ(r.summary["sim_duration_s"], 25.0) << what;
  for (const auto& [name, n] : r.summary["nodes"].items()) {
    EXPECT_EQ(n["errors"], 0) << what << ": node " << name;
    if (name != nan_node) {
      EXPECT_EQ(n["rejected_nonfinite"], 0) << what << ": node " << name << " published non-finite values";
    }
  }
  // Every figure of every node's metrics finite: the eval nodes' scores and the predictors'
  // guard figures alike.
  for (const auto& [name, m] : r.summary["metrics"].items()) {
    for (const auto& [key, v] : m.items()) {
      if (v.is_number()) EXPECT_TRUE(std::isfinite(v.get<double>())) << what << ": " << name << "." << key;
    }
    if (m.contains("rmse_m")) EXPECT_TRUE(m.contains("max_abs_m")) << what << ": " << name;
  }
  // Every estimate recorded (finite, checked while reading); fusion.ekf's `out` counts its
  // events too.
  const auto out = r.node("fusion")["out"].get<std::uint64_t>();
  EXPECT_GT(r.estimates, 100000u) << what;
  EXPECT_LE(r.estimates, out) << what;
  EXPECT_LE(out - r.estimates, 100u) << what;
}

void print(const char* what, const Outcome& fault, const Outcome& clean, double t0, double t1) {
  const auto [rf, mf] = fault.error_in(t0, t1);
  const auto [rc, mc] = clean.error_in(t0, t1);
  std::printf("%s: estimate error in [%.1f, %.1f) s: RMSE %.3f mm, max %.3f mm (fault-free %.3f / %.3f mm); "
              "whole run RMSE %.3f mm (fault-free %.3f mm)\n",
              what, t0, t1, rf * 1e3, mf * 1e3, rc * 1e3, mc * 1e3,
              fault.summary["metrics"]["eval_fusion"]["rmse_m"].get<double>() * 1e3,
              clean.summary["metrics"]["eval_fusion"]["rmse_m"].get<double>() * 1e3);
}

/// From `from` on, the error over the next 2 s is within `slack` of the fault-free run's.
void expect_recovered(const Outcome& fault, const Outcome& clean, double from, double slack, const char* what) {
  const auto [rf, mf] = fault.error_in(from, from + 2.0);
  const auto [rc, mc] = clean.error_in(from, from + 2.0);
  std::printf("%s: from %.2f s: RMSE %.3f mm, max %.3f mm (fault-free %.3f / %.3f mm)\n", what, from, rf * 1e3, mf * 1e3,
              rc * 1e3, mc * 1e3);
  EXPECT_LE(mf, mc + slack) << what << ": not recovered " << from << " s into the run";
  EXPECT_LE(rf, rc + slack) << what;
}

TEST(FaultScenarios, CameraOutageOfThreeSecondsDuringMotion) {
  const Outcome f = run("camera_outage"), c = run("camera_outage", {"args.outage_duration=0"});
  expect_sound(f, "camera_outage");
  expect_sound(c, "camera_outage fault-free");
  print("camera outage 5-8 s", f, c, 5.0, 8.0);
  EXPECT_GT(f.node("faults")["dropped"].get<int>(), 150) << "about 180 frames in 3 s at 60 fps";
  EXPECT_TRUE(f.has_event("outage from t=5"));
  EXPECT_TRUE(f.has_event("frames withheld"));
  // fusion.ekf: the outage 0.5 s after the last frame arrived, and the frames' return.
  const double reported = f.event_time("camera outage: no frame");
  EXPECT_GT(reported, 5.0);
  EXPECT_LT(reported, 5.8);
  const double back = f.event_time("camera back after");
  EXPECT_GT(back, 8.0);
  EXPECT_LT(back, 8.3);
  // Type 4 fills with the model meanwhile: measured 0.60 mm RMSE, 1.26 mm worst (0.58 and
  // 1.22 mm without the outage).
  const auto [rmse, worst] = f.error_in(5.0, 8.0);
  EXPECT_LE(rmse, 1.0e-3) << "estimate RMSE during the outage";
  EXPECT_LE(worst, 2.5e-3) << "largest estimate error during the outage";
  // Recovered 0.5 s after the frames return: the next 2 s as without the outage (+0.5 mm).
  expect_recovered(f, c, 8.5, 0.5e-3, "camera outage");
}

// Type 3 fills with the camera extrapolated: only 0.15 s past the newest frame (fusion.ekf's
// `extrapolate`), then the accelerometer alone. Measured 115 mm worst in the outage (as type
// 5; the parabola run on through it reached 1.3 m), back under 1 mm within 1 s of the frames.
TEST(FaultScenarios, CameraOutageWithFusionTypeThree) {
  const Outcome f = run("camera_outage", {"fusion.type=3"});
  expect_sound(f, "camera_outage type 3");
  const auto [rmse, worst] = f.error_in(5.0, 9.0);
  std::printf("camera outage, type 3: estimate error in [5, 9) s: RMSE %.3f mm, max %.3f mm; [9, 11) s max %.3f mm\n",
              rmse * 1e3, worst * 1e3, f.error_in(9.0, 11.0).second * 1e3);
  EXPECT_LE(worst, 0.15) << "the accelerometer alone drifts, but no parabola runs away";
  EXPECT_LE(f.error_in(9.0, 11.0).second, 1.5e-3) << "recovered within 1 s of the frames' return";
}

TEST(FaultScenarios, CameraFramesOutOfOrderAndDuplicated) {
  const Outcome f = run("camera_disorder"), c = run("camera_disorder", {"args.disorder=0", "args.duplicate=0"});
  expect_sound(f, "camera_disorder");
  expect_sound(c, "camera_disorder fault-free");
  print("camera disorder 2-10 s", f, c, 2.0, 10.0);
  EXPECT_TRUE(f.has_event("disorder window over"));
  EXPECT_TRUE(f.has_event("camera frame dropped (duplicate capture time"));
  // fusion.ekf drops each duplicate (the tracker passes them on) and nothing else.
  EXPECT_GT(f.node("fusion")["dropped"].get<int>(), 50);
  EXPECT_EQ(c.node("fusion")["dropped"].get<int>(), 0);
  // Measured 0.887 mm RMSE, 2.778 mm worst (0.880 and 2.778 mm in order).
  const auto [rmse, worst] = f.error_in(2.0, 10.0);
  const auto [crmse, cworst] = c.error_in(2.0, 10.0);
  EXPECT_LE(rmse, crmse + 0.3e-3) << "frames out of order are applied at their capture time";
  EXPECT_LE(worst, cworst + 1e-3);
  expect_recovered(f, c, 10.5, 0.3e-3, "camera disorder");
}

TEST(FaultScenarios, CameraLagJumpsFromATenthToAFifthOfASecond) {
  const Outcome f = run("camera_lag_jump"), c = run("camera_lag_jump", {"args.lag_jump=0"});
  expect_sound(f, "camera_lag_jump");
  expect_sound(c, "camera_lag_jump fault-free");
  print("camera lag jump at 5 s", f, c, 5.0, 11.0);
  EXPECT_TRUE(f.has_event("lag jump at t=5"));
  EXPECT_EQ(f.node("fusion")["dropped"].get<int>(), 0) << "0.2 s is within fusion.ekf's history";
  // Measured 0.50 mm RMSE, 1.25 mm worst to the end of the motion (0.49, 1.22 mm at 0.1 s).
  const auto [rmse, worst] = f.error_in(5.0, 11.0);
  EXPECT_LE(rmse, 1.0e-3);
  EXPECT_LE(worst, 2.5e-3);
  // The lag stays 0.2 s: "recovered" means the stop's transient (11-12 s) is no worse
  // than with 0.1 s, within 0.5 mm, from 12 s on.
  expect_recovered(f, c, 12.0, 0.5e-3, "camera lag jump");
}

TEST(FaultScenarios, AccelerometerFaults) {
  const Outcome f = run("accel_faults");
  const Outcome c = run("accel_faults", {"args.limit=0", "args.accel_limit=14.7", "args.nan_count=0", "args.stuck_duration=0", "args.backwards_count=0",
                                     "args.decimate=1"});
  expect_sound(f, "accel_faults", "faults");
  expect_sound(c, "accel_faults fault-free");
  print("accelerometer faults 3-11 s", f, c, 3.0, 11.0);
  // The NaN burst: refused by the runtime at publication, counted there.
  EXPECT_EQ(f.node("faults")["rejected_nonfinite"], 1100);
  EXPECT_TRUE(f.has_event("NaN burst over"));
  // Backwards timestamps (each 10 ms early, behind every sample before them): fusion.ekf
  // cannot go back and drops them, counted, and nothing else.
  EXPECT_TRUE(f.has_event("50 early ones"));
  EXPECT_EQ(f.node("fusion")["dropped"], 50);
  EXPECT_EQ(c.node("fusion")["dropped"], 0);
  // Saturation: the x axis clipped at 1.5 m/s^2, taken by fusion.ekf as saturated.
  EXPECT_TRUE(f.has_event("saturating x at +-1.5"));
  EXPECT_TRUE(f.has_event("fusion: accelerometer saturated"));
  EXPECT_FALSE(c.has_event("fusion: accelerometer saturated"));
  // The rate change: a quarter of the samples from 9 s on.
  EXPECT_EQ(f.node("faults")["dropped"].get<int>(), 1100 + 3 * (25 - 9) * 11000 / 4);
  EXPECT_TRUE(f.has_event("stuck samples"));
  EXPECT_TRUE(f.has_event("rate divided by 4"));
  // Measured 0.76 mm RMSE, 2.18 mm worst over the faults (0.68 and 1.95 mm without).
  const auto [rmse, worst] = f.error_in(3.0, 11.0);
  EXPECT_LE(rmse, 1.2e-3);
  EXPECT_LE(worst, 3.5e-3);
  // The saturation and the quarter rate go on: from 12 s on within 0.5 mm of fault-free.
  expect_recovered(f, c, 12.0, 0.5e-3, "accelerometer faults");
  // The stuck axis (5-5.5 s) is forgotten 0.5 s after it ends.
  expect_recovered(f, c, 6.0, 0.5e-3, "accelerometer stuck axis");
}

}  // namespace
