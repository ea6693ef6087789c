// The predictors' `drive` (issue 17): with `drive: cycle` the input they know in advance
// is the rig's drive cycle (tipcast/models/drive_cycle.hpp), the same one rig.mflm runs; with
// `drive: step` (the default) the step as before.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>
#include <tuple>
#include <vector>

#include "harness.hpp"
#include "test_support.hpp"
#include "tipcast/models/drive_cycle.hpp"

namespace {

using tipcast_test::Observed;
using tipcast_test::run_pipeline;
using tipcast_test::yaml_list;

/// A change of the input voltage: when, from, to.
struct Change {
  double t, from, to;
};

/// The rig's voltage changes: rig.mflm alone on `drive: cycle` for `seconds`, through the
/// tipcast binary, its 1 kHz voltage recorded.
std::vector<Change> rig_changes(double seconds) {
  tipcast_test::TempDir tmp;
  tipcast_test::write_file(tmp / "rig.yaml", "name: rig\nclock: fast\nduration: " + std::to_string(seconds) +
                                                 "\nnodes:\n  rig: {kind: rig.mflm, params: {drive: cycle}}\n"
                                                 "record: {topics: [rig/voltage]}\n");
  const auto r = tipcast_test::run_tipcast(
      {"run", (tmp / "rig.yaml").string(), "--quiet", "--no-server", "--record", (tmp / "rec").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<Change> out;
  const auto v = tipcast_test::read_numeric_csv(tmp / "rec" / "rig.voltage.csv");
  for (std::size_t k = 1; k < v.size(); ++k) {
    if (v[k][1] != v[k - 1][1]) out.push_back({v[k][0], v[k - 1][1], v[k][1]});
  }
  return out;
}

TEST(PredictorDriveCycle, ModalRunsTheRigsCycle) {
  // predict.modal announces every change of the voltage it runs ahead with ("start: voltage
  // A -> B V"), at its filter step: fed an accelerometer only, that is its schedule alone.
  const int n = 8200;  // 100 Hz over 82 s: two cycles and a bit
  std::vector<Change> seen;
  const std::regex change(R"(voltage (-?[0-9.]+) -> (-?[0-9.]+) V)");
  const Observed o = run_pipeline(R"(
name: modal_cycle
duration: 82
nodes:
  acc: {kind: test.sequence, params: {type: vector3, t: )" + yaml_list(n, [](int i) { return (i + 1) * 0.01; }) +
                                      ", value: " + yaml_list(n, [](int) { return 0.0; }) + R"(}}
  pos: {kind: test.sequence, params: {t: [], value: []}}
  pred: {kind: predict.modal, params: {drive: cycle}, inputs: {accel: acc/out, position: pos/out}}
)",
                                  [&](tipcast::Runtime&, const tipcast::Topic& topic, const tipcast::Message& m) {
                                    if (topic.name != tipcast::kEventsTopic) return;
                                    std::smatch match;
                                    const std::string& text = m.as<tipcast::Event>().str();
                                    if (std::regex_search(text, match, change)) {
                                      seen.push_back({tipcast::time_to_seconds(m.t), std::stod(match[1]), std::stod(match[2])});
                                    }
                                  });
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const std::vector<Change> rig = rig_changes(82);
  ASSERT_EQ(rig.size(), 2 * 11u + 1u) << "11 changes a cycle (40 s stays at 0 V), twice, then the start at 81 s";
  ASSERT_EQ(seen.size(), rig.size());
  for (std::size_t i = 0; i < rig.size(); ++i) {
    // The filter's step closes when the next 10 ms sample arrives.
    EXPECT_GE(seen[i].t, rig[i].t - 1e-9) << i;
    EXPECT_LE(seen[i].t, rig[i].t + 0.011) << i;
    EXPECT_NEAR(seen[i].from, rig[i].from, 1e-6) << "at " << rig[i].t;
    EXPECT_NEAR(seen[i].to, rig[i].to, 1e-6) << "at " << rig[i].t;
  }
  // And the rig's are the documented table's.
  EXPECT_NEAR(rig[0].t, 1.0, 1e-9);
  EXPECT_EQ(rig[0].to, 2.68);
  EXPECT_NEAR(rig[2].t, 10.0, 1e-9);
  EXPECT_EQ(rig[2].to, -2.68);
  EXPECT_NEAR(rig[10].t, 39.0, 1e-9);
  EXPECT_NEAR(rig[11].t, 41.0, 1e-9);
}

/// The predictions of `kind` fed a zero input at 100 Hz for 14 s, on `schedule` params.
std::vector<tipcast::Message> predictions(const std::string& kind, const std::string& input, const std::string& type,
                                          const std::string& schedule) {
  const int n = 1400;
  const Observed o = run_pipeline(R"(
name: schedule
duration: 14
nodes:
  in: {kind: test.sequence, params: {type: )" + type + ", t: " + yaml_list(n, [](int i) { return (i + 1) * 0.01; }) +
                                  ", value: " + yaml_list(n, [](int) { return 0.0; }) + R"(}}
  pred: {kind: )" + kind + ", params: " + schedule + ", inputs: {" + input + R"(: in/out}}
)");
  EXPECT_TRUE(o.result.ok) << o.result.error;
  return o.topic("pred/prediction");
}

TEST(PredictorDriveCycle, ModelBasedPredictorsRunTheCycleAhead) {
  // The cycle's first 10 s are a 6 s step of `voltage` from 1 s; then it reverses. The
  // thesis's model run ahead on the cycle gives, bit for bit, the predictions it gives on
  // that step until the horizon reaches the reversal, and others after it. The guard is
  // off: this pins the thesis's algorithm (guarded, it rightly falls back here, where the
  // test's camera holds 0 while the model predicts motion).
  const std::vector<std::tuple<std::string, std::string, std::string>> kinds = {
      {"predict.model_based", "camera", "scalar"}, {"predict.ekf_model_based", "estimate", "estimate"}};
  for (const auto& [kind, input, type] : kinds) {
    const auto cycle = predictions(kind, input, type, "{drive: cycle, guard: false}");
    const auto step = predictions(kind, input, type, "{drive: step, step_start: 1, step_duration: 6, guard: false}");
    const auto by_default = predictions(kind, input, type, "{guard: false}");
    const auto explicit_step = predictions(kind, input, type, "{drive: step, guard: false}");
    ASSERT_GT(cycle.size(), 1000u) << kind;
    ASSERT_EQ(cycle.size(), step.size()) << kind;
    ASSERT_EQ(by_default.size(), explicit_step.size()) << kind;
    for (std::size_t i = 0; i < by_default.size(); ++i) {
      ASSERT_EQ(by_default[i].as<tipcast::Prediction>().value, explicit_step[i].as<tipcast::Prediction>().value) << kind;
    }
    double before = 0, after = 0;
    for (std::size_t i = 0; i < cycle.size(); ++i) {
      const auto& c = cycle[i].as<tipcast::Prediction>();
      const auto& s = step[i].as<tipcast::Prediction>();
      ASSERT_EQ(c.t_target, s.t_target);
      const double diff = std::abs(c.value - s.value);
      if (tipcast::time_to_seconds(c.t_target) < 9.99) {
        before = std::max(before, diff);
      } else {
        after = std::max(after, diff);
      }
    }
    EXPECT_EQ(before, 0.0) << kind << ": the same input up to the reversal at 10 s";
    EXPECT_GT(after, 1e-4) << kind << ": the reversal at 10 s is in the cycle's predictions, not the step's";
  }
}

TEST(PredictorDriveCycle, EveryPredictorTakesDriveAndNamesItsChoices) {
  for (const std::string kind : {"predict.model_based", "predict.ekf_model_based", "predict.modal"}) {
    const std::string errors = tipcast_test::build_errors("name: bad\nduration: 1\nnodes:\n  pred: {kind: " + kind +
                                                          ", params: {drive: loop}}\n");
    EXPECT_NE(errors.find("drive"), std::string::npos) << kind << ": " << errors;
    EXPECT_NE(errors.find("cycle"), std::string::npos) << kind << ": " << errors;
  }
}

}  // namespace
