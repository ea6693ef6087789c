// The rig kinds' parameters (issue 18): every parameter of rig.mflm, rig.beam_bench and
// rig.linear_track comes from a described struct (ParamSpec::group set), the library
// structs' descriptions (RigParams, the sensors', the shared VoltageSchedule) are what the
// nodes declare, field for field, every default passes its own range check and the
// structs' validate(), and a cross-field rule is refused naming its field, through the
// node's schema (what the runtime checks) and through `tipcast validate`.
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "sensor_node_params.hpp"
#include "test_support.hpp"
#include "tipcast/models/constant_bounds.hpp"
#include "tipcast/models/voltage_schedule.hpp"
#include "tipcast/plugin_registry.hpp"
#include "tipcast/rig/accelerometer.hpp"
#include "tipcast/rig/ir_range.hpp"
#include "tipcast/rig/led_camera.hpp"
#include "tipcast/rig/rig_params.hpp"
#include "tipcast/rig/webcam.hpp"

namespace {

using namespace tipcast;
using namespace tipcast::rig;

const PluginRegistry& registry() {
  static const PluginRegistry* reg = [] {
    auto* r = new PluginRegistry();  // leaked: plugins are never unloaded
    if (auto why = r->load(tipcast_test::plugin_dir() / "libtipcast_rig.so")) ADD_FAILURE() << *why;
    return r;
  }();
  return *reg;
}

/// A node of `kind` after setup(): its spec refers into the node, so both are kept.
struct Declared {
  NodeSpec spec;
  std::unique_ptr<Node> node;
};

std::unique_ptr<Declared> declare(const std::string& kind) {
  auto d = std::make_unique<Declared>();
  const KindInfo* info = registry().find(kind);
  if (!info) {
    ADD_FAILURE() << "no kind " << kind;
    return d;
  }
  d->node = registry().create(*info, d->spec);
  return d;
}

/// Every field of S is a parameter of `spec` with S's description exactly, all in one group.
/// Returns the names found.
template <class S>
std::set<std::string> expect_declared(const NodeSpec& spec, const std::string& kind) {
  std::set<std::string> names;
  std::string group;
  for (const auto& f : fields_of<S>().fields()) {
    const ParamSpec* p = spec.find_param(f.spec.name);
    if (!p) {
      ADD_FAILURE() << kind << " does not declare " << f.spec.name;
      continue;
    }
    names.insert(p->name);
    const std::string where = kind + "." + p->name;
    EXPECT_EQ(p->type, f.spec.type) << where;
    EXPECT_EQ(p->default_value, f.spec.default_value) << where;
    EXPECT_EQ(p->min, f.spec.min) << where;
    EXPECT_EQ(p->max, f.spec.max) << where;
    EXPECT_EQ(p->unit, f.spec.unit) << where;
    EXPECT_EQ(p->choices, f.spec.choices) << where;
    EXPECT_EQ(p->runtime, f.spec.runtime) << where;
    EXPECT_EQ(p->description, f.spec.description) << where;
    if (group.empty()) group = p->group;
    EXPECT_EQ(p->group, group) << where << ": the struct's fields form one group";
  }
  return names;
}

void expect_from_structs(const NodeSpec& spec, const std::string& kind) {
  ASSERT_FALSE(spec.params().empty()) << kind;
  std::map<std::string, ParamValue> defaults;
  for (const ParamSpec& p : spec.params()) {
    EXPECT_FALSE(p.group.empty()) << kind << "." << p.name << " is not a field of a described struct";
    EXPECT_EQ(check_param_value(p, p.default_value), std::nullopt) << kind << "." << p.name << ": the default fails its range";
    EXPECT_TRUE(p.assign) << kind << "." << p.name;
    defaults[p.name] = p.default_value;
  }
  const auto problem = spec.check_groups(defaults);
  EXPECT_FALSE(problem) << kind << ": defaults refused by validate(): " << problem->field << " " << problem->message;
  std::set<std::string> unique;
  for (const ParamSpec& p : spec.params()) EXPECT_TRUE(unique.insert(p.name).second) << kind << " declares " << p.name << " twice";
}

/// Adds `b` to `a`, failing on a name both hold (one struct per parameter).
void merge(std::set<std::string>& a, const std::set<std::string>& b) {
  for (const auto& n : b) EXPECT_TRUE(a.insert(n).second) << n << " is in two structs";
}

std::set<std::string> names_of(const NodeSpec& spec) {
  std::set<std::string> out;
  for (const ParamSpec& p : spec.params()) out.insert(p.name);
  return out;
}

TEST(RigParams, MflmDeclaresTheLibraryStructsAndNodeStructsOnly) {
  const auto d = declare("rig.mflm");
  expect_from_structs(d->spec, "rig.mflm");
  std::set<std::string> library;
  merge(library, expect_declared<models::VoltageSchedule>(d->spec, "rig.mflm"));
  merge(library, expect_declared<RigParams>(d->spec, "rig.mflm"));
  merge(library, expect_declared<TruthStreamParams>(d->spec, "rig.mflm"));
  merge(library, expect_declared<AccelerometerParams>(d->spec, "rig.mflm"));
  merge(library, expect_declared<IrRangeParams>(d->spec, "rig.mflm"));
  merge(library, expect_declared<LongRangeIrParams>(d->spec, "rig.mflm"));
  merge(library, expect_declared<LedCameraParams>(d->spec, "rig.mflm"));
  merge(library, expect_declared<WebcamParams>(d->spec, "rig.mflm"));
  // The rest are rig.mflm's own (MflmDriveParams, MflmNodeParams in mflm_node.cpp).
  std::set<std::string> own;
  for (const auto& n : names_of(d->spec)) {
    if (!library.count(n)) own.insert(n);
  }
  // voltage_profile and profile_interpolation moved into the shared VoltageSchedule (issue 19:
  // the predictors may follow the same profile as a planned drive).
  EXPECT_EQ(own, (std::set<std::string>{"disturbances", "initial_tip_deflection",
                                        "hold_base", "encoder_rate", "voltage_rate", "encoder_counts_per_rev",
                                        "encoder_error_rate"}));
  // As many parameters as before the structs (7 drive, 39 rig, 7 node, 12 + 7 + 3 sensors, 11 camera, 18 webcam),
  // and issue 19's three rig variant parameters (torque_ripple, torque_ripple_per_rev, first_mode_frequency).
  EXPECT_EQ(d->spec.params().size(), 107u);
  // The drive and the voltage schedule: the shared struct's defaults, the pipelines' args.
  const ParamSpec* voltage = d->spec.find_param("voltage");
  ASSERT_TRUE(voltage);
  EXPECT_EQ(voltage->default_value, ParamValue{2.68});
  EXPECT_EQ(voltage->min, -24.0);
  EXPECT_EQ(voltage->max, 24.0);
  EXPECT_EQ(d->spec.find_param("drive")->choices, (std::vector<std::string>{"step", "cycle"}));
  EXPECT_EQ(d->spec.find_param("modes")->type, ParamType::integer);
  EXPECT_EQ(d->spec.find_param("modes")->default_value, ParamValue{std::int64_t{2}});
  EXPECT_EQ(d->spec.find_param("table_beam_mass")->default_value, ParamValue{models::kD12BeamMass});
}

TEST(RigParams, BenchRigsDeclareTheSameStructsAsTheMflm) {
  const auto bench = declare("rig.beam_bench");
  expect_from_structs(bench->spec, "rig.beam_bench");
  std::set<std::string> library;
  merge(library, expect_declared<RigParams>(bench->spec, "rig.beam_bench"));
  merge(library, expect_declared<TruthStreamParams>(bench->spec, "rig.beam_bench"));
  merge(library, expect_declared<IrRangeParams>(bench->spec, "rig.beam_bench"));
  merge(library, expect_declared<LedCameraParams>(bench->spec, "rig.beam_bench"));
  EXPECT_EQ(names_of(bench->spec).size(), library.size() + 1);
  EXPECT_TRUE(bench->spec.find_param("initial_deflection"));

  const auto track = declare("rig.linear_track");
  expect_from_structs(track->spec, "rig.linear_track");
  library.clear();
  merge(library, expect_declared<TruthStreamParams>(track->spec, "rig.linear_track"));
  merge(library, expect_declared<AccelerometerParams>(track->spec, "rig.linear_track"));
  std::set<std::string> own;
  for (const auto& n : names_of(track->spec)) {
    if (!library.count(n)) own.insert(n);
  }
  EXPECT_EQ(own, (std::set<std::string>{"speed", "acceleration", "length", "start", "gravity", "profile", "jerk",
                                        "truth_after_stop"}));
}

TEST(RigParams, QuantitiesTheModelsShareTakeTheModelsBounds) {
  const std::map<std::string, models::Bounds> shared = {
      {"emf_constant", models::bounds::kEmfConstant},       {"torque_constant", models::bounds::kTorqueConstant},
      {"resistance", models::bounds::kResistance},          {"inductance", models::bounds::kInductance},
      {"gear_viscous", models::bounds::kViscous},           {"gravity", models::bounds::kGravity},
      {"wheel_radius", models::bounds::kWheelRadius},       {"youngs_modulus", models::bounds::kYoungsModulus},
      {"beam_width", models::bounds::kBeamWidth},           {"beam_thickness", models::bounds::kBeamThickness},
      {"beam_length", models::bounds::kBeamLength},         {"beam_density", models::bounds::kBeamDensity},
      {"payload", models::bounds::kPayload}};
  for (const std::string kind : {"rig.mflm", "rig.beam_bench"}) {
    const auto d = declare(kind);
    for (const auto& [name, b] : shared) {
      const ParamSpec* p = d->spec.find_param(name);
      ASSERT_TRUE(p) << kind << "." << name;
      EXPECT_EQ(p->min, b.min) << kind << "." << name;
      EXPECT_EQ(p->max, b.max) << kind << "." << name;
    }
  }
  const auto track = declare("rig.linear_track");
  EXPECT_EQ(track->spec.find_param("gravity")->min, models::bounds::kGravity.min);
  EXPECT_EQ(track->spec.find_param("gravity")->max, models::bounds::kGravity.max);
}

TEST(RigParams, EveryLibraryDefaultPassesItsOwnChecks) {
  EXPECT_EQ(check_fields(RigParams{}), std::nullopt);
  EXPECT_EQ(check_fields(AccelerometerParams{}), std::nullopt);
  EXPECT_EQ(check_fields(IrRangeParams{}), std::nullopt);
  EXPECT_EQ(check_fields(LongRangeIrParams{}), std::nullopt);
  EXPECT_EQ(check_fields(LedCameraParams{}), std::nullopt);
  EXPECT_EQ(check_fields(WebcamParams{}), std::nullopt);
  EXPECT_EQ(check_fields(TruthStreamParams{}), std::nullopt);
}

TEST(RigParams, TheFrequencyTableMustPairUpAndIncrease) {
  RigParams p;
  p.table_omega.pop_back();
  auto problem = check_fields(p);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "table_omega");
  p = RigParams{};
  std::swap(p.table_mass[1], p.table_mass[2]);
  problem = check_fields(p);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "table_mass");
  EXPECT_EQ(problem->message, "must increase");
  p = RigParams{};
  p.table_mass.clear();
  p.table_omega.clear();
  EXPECT_EQ(check_fields(p), std::nullopt) << "an empty table: no calibration";
  p = RigParams{};
  p.rolling_static = p.rolling_coulomb / 2;
  problem = check_fields(p);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "rolling_static");

  // Through the node's schema, as the runtime checks a pipeline's values.
  const auto d = declare("rig.mflm");
  std::map<std::string, ParamValue> values;
  values["table_mass"] = std::vector<double>{0.107, 0.117, 0.127};
  values["table_omega"] = std::vector<double>{16.0, 14.0};
  problem = d->spec.check_groups(values);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "table_omega");
  values["table_omega"] = std::vector<double>{16.0, 14.0, 13.0};
  EXPECT_FALSE(d->spec.check_groups(values));
  values["table_mass"] = std::vector<double>{0.107, 0.127, 0.117};
  problem = d->spec.check_groups(values);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "table_mass");
}

TEST(RigParams, SensorListsNeedTheirLengths) {
  AccelerometerParams a;
  a.gain = {0.4, 0.4};
  auto problem = check_fields(a);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "accel_gain");
  EXPECT_THROW(Accelerometer(a, 1), std::invalid_argument);
  a = AccelerometerParams{};
  a.cross_axis.push_back(0.0);
  problem = check_fields(a);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "accel_cross_axis");
  IrRangeParams ir;
  ir.d_max = ir.d_min;
  problem = check_fields(ir);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "ir_d_max");
  LedCameraParams cam;
  cam.exposure = 0.02;  // longer than a 60 fps frame
  problem = check_fields(cam);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "camera_exposure");
}

TEST(RigParams, ACrossFieldRuleIsAConfigurationErrorNamingTheField) {
  tipcast_test::TempDir tmp;
  tipcast_test::write_file(tmp / "table.yaml",
                           "name: table\nclock: fast\nduration: 1\nnodes:\n"
                           "  rig: {kind: rig.mflm, params: {table_mass: [0.107, 0.117], table_omega: [16]}}\n"
                           "  bench: {kind: rig.beam_bench, params: {table_mass: [0.117, 0.107], table_omega: [16, 14]}}\n"
                           "  track: {kind: rig.linear_track, params: {speed: 2}}\n");
  const auto r = tipcast_test::run_tipcast({"validate", (tmp / "table.yaml").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("table.yaml:5:"), std::string::npos) << "at the parameter's line: " << r.err;
  EXPECT_NE(r.err.find("parameter 'rig.table_omega' must have one frequency per table_mass entry (1 against 2)"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("parameter 'bench.table_mass' must increase"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("parameter 'track.acceleration' must be at least speed^2 / length"), std::string::npos) << r.err;
}

}  // namespace
