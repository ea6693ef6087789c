// The predictors' parameters are their described structs (issue 18): each predict kind's
// schema is its structs' fields (the shared VoltageSchedule among them); the names,
// defaults, ranges, units and runtime flags are those pipelines saw before; the library's
// ModalFilterParams{} is the filter predict.modal builds by default (it was not: step 1e-3,
// accel_noise 0.15, beam_noise 0.5, ... against the node's 2e-3, 0.3, 0.01, ...); and
// ModalFilterParams::validate() refuses a drive lag or a history shorter than a step, naming
// the field, in the library and in a pipeline.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "../fusion/schema_check.hpp"
#include "harness.hpp"
#include "predictor_params.hpp"
#include "tipcast/fusion/sensor_fields.hpp"
#include "tipcast/models/voltage_schedule.hpp"
#include "tipcast/predict/horizon.hpp"
#include "tipcast/predict/modal_filter.hpp"
#include "tipcast/predict/prediction_guard.hpp"

namespace {

using namespace tipcast;
using namespace tipcast::predict;
using tipcast_test::group_of;
using tipcast_test::Pinned;

TEST(PredictParams, EachKindsSchemaIsItsStructs) {
  tipcast_test::expect_schema_is_structs(
      "predict.modal", {group_of<ModalNodeParams>("modal predictor"), group_of<models::VoltageSchedule>("voltage schedule"),
                        group_of<PredictorParams>("predictor"), group_of<ModalFilterParams>("modal filter"),
                        group_of<ModalGuardParams>("prediction guard")});
  tipcast_test::expect_schema_is_structs(
      "predict.model_based", {group_of<BeamHorizonParams>("horizon"), group_of<models::VoltageSchedule>("voltage schedule"),
                              group_of<PredictorParams>("predictor"), group_of<ModelBasedParams>("model-based predictor"),
                              group_of<GuardParams>("prediction guard")});
  tipcast_test::expect_schema_is_structs(
      "predict.ekf_model_based", {group_of<EkfModelBasedParams>("EKF model-based predictor"), group_of<BeamHorizonParams>("horizon"),
                                  group_of<models::VoltageSchedule>("voltage schedule"), group_of<PredictorParams>("predictor"),
                                  group_of<GuardParams>("prediction guard")});
}

// What every predictor declared through predictor_support.hpp's ScheduleParams at ad0ec8b.
std::vector<Pinned> schedule_before(bool grid) {
  std::vector<Pinned> p = {
      {"horizon", 0.15, 0.001, 2.0, "s", true},
      {"voltage", 2.68, -24, 24, "V"},
      {"step_start", 1.0, 0, std::nullopt, "s"},
      {"step_duration", 10.0, std::nullopt, std::nullopt, "s"},
      {"drive", std::string("step"), std::nullopt, std::nullopt, "", false, {"step", "cycle"}},
      {"payload", 0.0, 0, 1, "kg"},
      {"warn_after", 1.0, 1e-3, 1e6, "s"},
  };
  if (grid) p.push_back({"grid", 1e-3, 1e-5, 0.05, "s"});
  return p;
}

// The prediction guard every predictor declares (issue 19): on by default, every field
// runtime-settable.
const std::vector<Pinned> kGuard = {
    {"guard", true, std::nullopt, std::nullopt, "", true},
    {"guard_window", 3.0, 0.1, 60, "s", true},
    {"guard_margin", 1.1, 1, 100, "", true},
    {"guard_return", 0.8, 0.01, 1, "", true},
    {"guard_dwell", 1.0, 0, 60, "s", true},
    {"guard_fit", 1.5, 0.2, 10, "s", true},
    {"guard_bound", 3.0, 1, 1000, "", true},
    {"guard_floor", 0.005, 0, 10, "m", true},
    {"guard_trusted_floor", 0.05, 0, 10, "m", true},
    {"guard_tolerance", 1e-4, 0, 1, "m", true},
};

std::vector<Pinned> plus(std::vector<Pinned> a, const std::vector<Pinned>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The schemas at ad0ec8b, read off their spec.param calls. One deliberate change:
// predict.modal's `history` is fusion.ekf's now (one definition, CameraFrameHistory), its
// minimum 0.001 s where it was 0.01 s (wider: every value accepted before still is; the
// new lower values are still refused by validate() unless longer than a step). Issue 19
// added parameters (none renamed or removed; two defaults changed, camera_noise 2e-5 -> 4e-5
// and beam_noise 0.01 -> 0.004, retuned on the rig-variant tuning set): the guard, and
// predict.modal's start detection, missing-accelerometer clock, identified priors and preset,
// reverse motor constants, encoder gate and frequency acquisition.
TEST(PredictParams, NamesDefaultsRangesAndRuntimeFlagsAreThoseBefore) {
  const std::vector<Pinned> kModalBefore = {
                                                                                       {"step", 2e-3, 1e-4, 0.02, "s"},
                                                                                       {"beam_mass", 0.107, 1e-3, 10, "kg"},
                                                                                       {"tip_mass", 0.0075, 0, 10, "kg"},
                                                                                       {"tilt_gain", 27.9, -1e3, 1e3, "m/s^2/m"},
                                                                                       {"motor_gain", 0.0518, 1e-4, 10, "m/s/V"},
                                                                                       {"dead_band", 0.535, 0, 24, "V"},
                                                                                       {"time_constant", 0.206, 1e-3, 10, "s"},
                                                                                       {"drive_lag", 0.01, 1e-4, 1, "s"},
                                                                                       {"accel_noise", 0.3, 1e-4, 100, "m/s^2"},
                                                                                       {"camera_noise", 4e-5, 1e-7, 1, "m"},
                                                                                       {"encoder_noise", 1e-4, 1e-7, 1, "m"},
                                                                                       {"omega_sd", 0.05, 0, 1, ""},
                                                                                       {"gain_sd", 0.05, 0, 10, ""},
                                                                                       {"beam_noise", 0.004, 0, 100, "m/s^2/sqrt(s)"},
                                                                                       {"platform_noise", 0.03, 0, 100, "m/s^2/sqrt(s)"},
                                                                                       {"transient_noise", 1.0, 0, 1000, "m/s^2/sqrt(s)"},
                                                                                       {"bias_walk", 0.11, 0, 100, "m/s^2/sqrt(s)"},
                                                                                       {"transient", 0.3, 0, 10, "s"},
                                                                                       {"history", 0.5, 0.001, 10, "s"},
                                                                                       {"accel_limit", 14.7, 0.1, 1e4, "m/s^2"},
                                                                                   };
  const std::vector<Pinned> kModalIssue19 = {
      {"start_step", 0.2, 0, 48, "V"},       {"start_hold", 0.02, 0, 10, "s"},   {"accel_timeout", 0.1, 1e-3, 1e3, "s"},
      {"frequency", 0.0, 0, 1e3, "rad/s"},    {"damping", 0.0, 0, 1, ""},         {"forcing_gain", 0.0, 0, 10, ""},
      {"preset", std::string(), std::nullopt, std::nullopt, ""},
      {"motor_gain_reverse", 0.0, 0, 10, "m/s/V"}, {"dead_band_reverse", 0.0, 0, 24, "V"},
      {"encoder_gate", 3.0, 0, 1e3, ""},      {"acquire_frequency", true, std::nullopt, std::nullopt, ""},
  };
  // Issue 19's planned drive, on every predictor: the schedule's scripted profile (the rig's
  // parameters, moved into the shared schedule) and what the horizon assumes.
  const std::vector<Pinned> kPlanned19 = {
      {"voltage_profile", std::vector<double>{}, -1e6, 1e6, ""},
      {"profile_interpolation", std::string("hold"), std::nullopt, std::nullopt, "", false, {"hold", "linear"}},
      {"voltage_lookahead", std::string("hold"), std::nullopt, std::nullopt, "", false, {"hold", "schedule"}},
  };
  tipcast_test::expect_schema_pinned(
      "predict.modal", plus(plus(plus(plus(schedule_before(false), kModalBefore), kGuard), kModalIssue19), kPlanned19));
  // Issue 19's identified preset on the two that run the thesis's model ahead (empty: none).
  const std::vector<Pinned> kModelAheadPreset19 = {{"preset", std::string(), std::nullopt, std::nullopt, ""}};
  tipcast_test::expect_schema_pinned(
      "predict.model_based",
      plus(plus(plus(plus(schedule_before(true), {{"history", 0.5, 0.01, 10, "s"}}), kGuard), kPlanned19), kModelAheadPreset19));
  tipcast_test::expect_schema_pinned(
      "predict.ekf_model_based",
      plus(plus(plus(plus(schedule_before(true), {{"type", std::int64_t{4}, 3, 4, ""}}), kGuard), kPlanned19), kModelAheadPreset19));
}

TEST(PredictParams, TheLibrarysModalFilterParamsAreTheNodesDefaults) {
  const NodeSpec spec = tipcast_test::schema_of("predict.modal");
  const ModalFilterParams library{};
  ASSERT_FALSE(fields_of<ModalFilterParams>().fields().empty());
  for (const auto& f : fields_of<ModalFilterParams>().fields()) {
    const ParamSpec* p = spec.find_param(f.spec.name);
    ASSERT_NE(p, nullptr) << f.spec.name;
    EXPECT_EQ(p->default_value, f.get(library)) << f.spec.name;
  }
  // The values the issue found disagreeing, by name.
  EXPECT_EQ(library.step, 2e-3);
  EXPECT_EQ(library.accel_noise, 0.3);
  EXPECT_EQ(library.beam_noise, 0.004);  // retuned in issue 19 (was 0.01)
  EXPECT_EQ(library.camera_noise, 4e-5);  // retuned in issue 19 (was 2e-5)
  // accel_limit and history: the one definition fusion.ekf takes too.
  EXPECT_EQ(library.saturation.accel_limit, fusion::AccelerometerSaturation{}.accel_limit);
  const NodeSpec ekf = tipcast_test::schema_of("fusion.ekf");
  for (const char* shared : {"accel_limit", "history"}) {
    SCOPED_TRACE(shared);
    const ParamSpec* a = spec.find_param(shared);
    const ParamSpec* b = ekf.find_param(shared);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->default_value, b->default_value);
    EXPECT_EQ(a->min, b->min);
    EXPECT_EQ(a->max, b->max);
    EXPECT_EQ(a->description, b->description);
  }
}

TEST(PredictParams, EveryPredictorTakesTheOneVoltageSchedule) {
  const auto& schedule = fields_of<models::VoltageSchedule>().fields();
  for (const char* kind : {"predict.modal", "predict.model_based", "predict.ekf_model_based"}) {
    const NodeSpec spec = tipcast_test::schema_of(kind);
    for (const auto& f : schedule) {
      const ParamSpec* p = spec.find_param(f.spec.name);
      ASSERT_NE(p, nullptr) << kind << "." << f.spec.name;
      EXPECT_EQ(p->group, "voltage schedule") << kind << "." << f.spec.name;
      EXPECT_EQ(p->description, f.spec.description) << kind << "." << f.spec.name;
    }
  }
}

TEST(PredictParams, TheVoltageScheduleIsTheStepOrTheDriveCycle) {
  models::VoltageSchedule s;
  EXPECT_EQ(s.at(0.999), 0.0);
  EXPECT_EQ(s.at(1.0), 2.68);
  EXPECT_EQ(s.at(10.999), 2.68);
  EXPECT_EQ(s.at(11.0), 0.0);
  s.step_duration = -1;  // for ever
  EXPECT_EQ(s.voltage_function()(1e6), 2.68);
  s.drive = "cycle";
  for (double t : {0.5, 3.0, 12.0, 20.0, 34.0, 37.0, 77.0}) EXPECT_EQ(s.voltage_function()(t), drive_cycle_voltage(t, 2.68)) << t;
  s.drive = "ramp";
  const auto problem = check_fields(s);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->field, "drive");
}

TEST(PredictParams, TheVoltageScheduleFollowsAProfileWhenGiven) {
  models::VoltageSchedule s;
  s.voltage_profile = {1.0, 2.0, 3.0, -1.5, 5.0, 0.0};
  EXPECT_EQ(check_fields(s), std::nullopt);
  const auto v = s.voltage_function();
  EXPECT_EQ(v(0.99), 0.0);
  EXPECT_EQ(v(1.0), 2.0);
  EXPECT_EQ(v(2.0), 2.0);
  EXPECT_EQ(v(3.5), -1.5);
  EXPECT_EQ(v(9.0), 0.0);
  s.profile_interpolation = "linear";
  EXPECT_DOUBLE_EQ(s.voltage_function()(2.0), 0.25);  // halfway from 2 V to -1.5 V
  s.voltage_profile.pop_back();
  ASSERT_TRUE(check_fields(s).has_value());
  EXPECT_EQ(check_fields(s)->message, "needs (t, V) pairs");
  s.voltage_profile = {0.0, 1.0};
  s.drive = "cycle";
  ASSERT_TRUE(check_fields(s).has_value());
  EXPECT_EQ(check_fields(s)->field, "voltage_profile");
}

TEST(PredictParams, ADriveLagOrAHistoryShorterThanAStepIsRefusedWithTheFieldNamed) {
  ModalFilterParams p;
  EXPECT_EQ(check_fields(p), std::nullopt);
  p.step = 0.02;  // in its range, but longer than the default drive lag 0.01 s
  auto problem = check_fields(p);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->field, "drive_lag");
  try {
    ModalFilter filter(p);
    FAIL() << "the filter took a drive lag shorter than its step";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("drive_lag: ", 0), 0u) << e.what();
  }
  p = ModalFilterParams{};
  p.frames.history = 0.001;  // in its range, shorter than a 2 ms step
  problem = check_fields(p);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->field, "history");

  // In a pipeline: refused before the node starts, at the parameter, named.
  const std::string errors = tipcast_test::build_errors(R"(
name: modal_bad_step
nodes:
  acc: {kind: test.sequence, params: {type: vector3, t: [0.001], value: [0]}}
  pos: {kind: test.sequence, params: {t: [0.001], value: [0]}}
  pred:
    kind: predict.modal
    params: {step: 0.02}
    inputs: {accel: acc/out, position: pos/out}
)");
  EXPECT_NE(errors.find("test.yaml:6:3: error: "), std::string::npos) << "at the node (drive_lag is not in the file): " << errors;
  EXPECT_NE(errors.find("parameter 'pred.drive_lag' must be at least a filter step"), std::string::npos) << errors;
  EXPECT_EQ(tipcast_test::build_errors(R"(
name: modal_step_and_lag
nodes:
  acc: {kind: test.sequence, params: {type: vector3, t: [0.001], value: [0]}}
  pos: {kind: test.sequence, params: {t: [0.001], value: [0]}}
  pred:
    kind: predict.modal
    params: {step: 0.02, drive_lag: 0.02}
    inputs: {accel: acc/out, position: pos/out}
)"),
            "");
}

}  // namespace
