// The fusion nodes' parameters are their described structs (issue 18): fusion.ekf's schema
// is TipEkfParams then EkfNodeParams (accel_limit and history through the shared
// AccelerometerSaturation and CameraFrameHistory), fusion.kf's is KfNodeParams; the names,
// defaults, ranges, units and runtime flags are the ones pipelines saw before; the library's
// TipEkfParams{} is the filter the node builds by default; the runtime-settable type still
// changes while a run goes on.
#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "fusion_node_params.hpp"
#include "harness.hpp"
#include "schema_check.hpp"
#include "tipcast/fusion/sensor_fields.hpp"
#include "tipcast/fusion/tip_ekf.hpp"

namespace {

using namespace tipcast;
using namespace tipcast::fusion;
using tipcast_test::group_of;
using tipcast_test::Pinned;

TEST(FusionParams, EkfSchemaIsTipEkfParamsThenEkfNodeParams) {
  tipcast_test::expect_schema_is_structs("fusion.ekf", {group_of<TipEkfParams>("tip EKF"), group_of<EkfNodeParams>("fusion node")});
}

TEST(FusionParams, KfSchemaIsKfNodeParams) {
  tipcast_test::expect_schema_is_structs("fusion.kf", {group_of<KfNodeParams>("multisensor KF")});
}

// The schema at ad0ec8b, before the structs, read off its spec.param calls.
TEST(FusionParams, EkfNamesDefaultsRangesAndRuntimeFlagsAreThoseBefore) {
  tipcast_test::expect_schema_pinned(
      "fusion.ekf", {
                        {"type", std::int64_t{4}, 1, 5, "", true},
                        {"accel_noise", 1.2, 1e-6, 1e3, "m/s^2", true},
                        {"camera_noise", 1.2 / 2602.0, 1e-7, 1, "m", true},
                        {"fill_noise", 1.2 / 2602.0, 1e-7, 1, "m", true},
                        {"fill_rate", 60.0, 0.1, 1e5, "Hz"},
                        {"history", 0.5, 0.001, 10, "s"},
                        {"base_window", 0.1, 0.002, 5, "s"},
                        {"accel_limit", 14.7, 0.1, 1e4, "m/s^2"},
                        {"outage", 0.5, 0.01, 1e3, "s"},
                        {"extrapolate", 0.15, 0.001, 10, "s"},
                        {"initial_variance", 1e-4, 1e-12, 1, "m^2"},
                        {"bias_walk", 0.0, 0, 100, "m/s^2/sqrt(s)"},
                        {"initial_bias", 0.0, 0, 100, "m/s^2"},
                        {"recalculation", false, std::nullopt, std::nullopt, ""},
                        {"payload", 0.0, 0, 1, "kg"},
                        // Added by issue 19 (the steps without an accelerometer).
                        {"model_noise", 0.3, 1e-6, 1e3, "m/s^2"},
                        {"beam_frequency", 0.0, 0, 1e3, "rad/s"},
                        {"beam_damping", 0.0, 0, 1, ""},
                        {"accel_bias", 0.0, -100, 100, "m/s^2"},
                        {"preset", std::string(), std::nullopt, std::nullopt, ""},
                    });
}

TEST(FusionParams, KfNamesDefaultsAndRangesAreThoseBefore) {
  tipcast_test::expect_schema_pinned("fusion.kf", {
                                                      {"process_noise", 1.2, 1e-9, 1e6, "m/s^2"},
                                                      {"r1", 1.2e-3, 1e-9, 1e3, "m"},
                                                      {"r2", 1.2e-3, 1e-9, 1e3, "m"},
                                                      {"r3", 1.2e-3, 1e-9, 1e3, "m"},
                                                      {"initial_variance", 1e-4, 1e-12, 1, "m^2"},
                                                  });
}

TEST(FusionParams, TheLibrarysTipEkfDefaultsAreTheNodes) {
  const NodeSpec spec = tipcast_test::schema_of("fusion.ekf");
  const TipEkfParams library{};
  for (const auto& f : fields_of<TipEkfParams>().fields()) {
    const ParamSpec* p = spec.find_param(f.spec.name);
    ASSERT_NE(p, nullptr) << f.spec.name;
    EXPECT_EQ(p->default_value, f.get(library)) << f.spec.name;
  }
  // The shared structs' single definitions are the ones the node takes.
  EXPECT_EQ(spec.find_param("accel_limit")->default_value, ParamValue{AccelerometerSaturation{}.accel_limit});
  EXPECT_EQ(spec.find_param("history")->default_value, ParamValue{CameraFrameHistory{}.history});
  EXPECT_EQ(spec.find_param("history")->description, fields_of<CameraFrameHistory>().fields().front().spec.description);
}

TEST(FusionParams, AValueOutOfItsRangeIsRefusedWithTheParameterNamed) {
  const std::string errors = tipcast_test::build_errors(R"(
name: bad_history
nodes:
  acc: {kind: test.sequence, params: {type: vector3, t: [0.001], value: [0]}}
  fusion: {kind: fusion.ekf, params: {history: 20}, inputs: {accel: acc/out}}
)");
  EXPECT_NE(errors.find("history"), std::string::npos) << errors;
  TipEkfParams p;
  p.frames.history = 20;
  const auto problem = check_fields(p);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->field, "history");
}

/// 1 s of a still accelerometer at 1 kHz into fusion.ekf type 5 (no camera, no fills), with
/// `accel_noise` set to `noise` at 0.5 s when given; the variance of w at the end.
double final_variance(std::optional<double> noise, std::optional<std::string>* refused = nullptr) {
  const auto list = tipcast_test::yaml_list;
  const std::string yaml = R"(
name: accel_noise_at_runtime
clock: fast
duration: 1
nodes:
  acc: {kind: test.sequence, params: {type: vector3, t: )" +
                           list(1000, [](int i) { return (i + 1) * 1e-3; }) + ", value: " + list(1000, [](int) { return 0.0; }) + R"(}}
  fusion: {kind: fusion.ekf, params: {type: 5}, inputs: {accel: acc/out}}
)";
  bool set = false;
  const auto o = tipcast_test::run_pipeline(yaml, [&](Runtime& rt, const Topic&, const Message& m) {
    if (noise && !set && m.t >= tipcast_test::ns(0.5)) {
      set = true;
      const auto error = rt.set_parameter("fusion", "accel_noise", ParamValue{*noise});
      if (refused) *refused = error;
    }
  });
  EXPECT_TRUE(o.result.ok) << o.result.error;
  return o.topic("fusion/estimate").back().as<Estimate>().variance;
}

// accel_noise is TipEkfParams' runtime field: set while running, on_parameter_changed hands
// it to the filter (the variance grows faster from then on); out of range, it is refused.
TEST(FusionParams, AccelNoiseSetWhileRunningReachesTheFilter) {
  const double unchanged = final_variance(std::nullopt);
  std::optional<std::string> refused;
  const double raised = final_variance(12.0, &refused);
  EXPECT_FALSE(refused.has_value()) << *refused;
  EXPECT_GT(raised, 5 * unchanged);  // 6.6e-3 against 6.8e-4 m^2: the last half second at 10x the sd
  const double refused_run = final_variance(1e9, &refused);
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused_run, unchanged) << "a refused value leaves the filter as it was";
}

}  // namespace
