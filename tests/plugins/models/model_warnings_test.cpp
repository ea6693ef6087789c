// What the model nodes say about input they drop or cannot use (issue 16, item 4): each
// cause once, as a warning (an event attributed to the node and a count in its `warnings`).
#include <gtest/gtest.h>

#include <string>

#include "harness.hpp"

namespace {

using tipcast_test::Observed;
using tipcast_test::run_pipeline;

using tipcast_test::events_with;

TEST(ModelWarnings, VoltageSamplesOutOfOrderAreCountedAndSaidOnce) {
  const Observed o = run_pipeline(R"(
name: mflm_disorder
duration: 1
nodes:
  volts: {kind: test.sequence, params: {t: [0.1, 0.2, 0.15, 0.3, 0.25, 0.4], t_avail: [0.1, 0.2, 0.2, 0.3, 0.3, 0.4], value: [3, 3, -3, 3, -3, 3]}}
  model: {kind: model.mflm, inputs: {voltage: volts/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.topic("model/deflection").size(), 4u);
  EXPECT_EQ(o.node("model").dropped, 2u);
  EXPECT_EQ(o.node("model").warnings, 1u);
  EXPECT_EQ(events_with(o, "model: samples older than the previous one on `voltage` are dropped"), 1);
}

TEST(ModelWarnings, AVoltageChangingSignDrivesThePlatformBothWaysWithoutAWord) {
  // Negative and sign-changing voltages are inputs the model uses (the platform backwards),
  // not ones it ignores: nothing dropped, nothing to say.
  const Observed o = run_pipeline(R"(
name: mflm_reverse
duration: 5
nodes:
  volts: {kind: test.sequence, params: {t: [0, 1, 3, 4], value: [6, -6, 6, -6]}}
  model: {kind: model.mflm, inputs: {voltage: volts/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const auto& v = o.topic("model/velocity");
  ASSERT_EQ(v.size(), 4u);
  EXPECT_GT(v[1].as<tipcast::Scalar>().value, 0.0);
  EXPECT_LT(v[2].as<tipcast::Scalar>().value, 0.0) << "driven backwards by -6 V";
  EXPECT_EQ(o.node("model").dropped, 0u);
  EXPECT_EQ(o.node("model").warnings, 0u);
}

TEST(ModelWarnings, ANegativeVoltageToD11sLinearModelIsSaidOnce) {
  // dead_zone: false is D.11's transfer function with the load torque a constant input: it
  // assumes a positive voltage, so a negative one is driven with the torque pushing the same
  // way; the default (the torque resisting the motion) says nothing (test above).
  const Observed o = run_pipeline(R"(
name: mflm_d11_reverse
duration: 5
nodes:
  volts: {kind: test.sequence, params: {t: [0, 1, 2, 3, 4], value: [3, -3, 3, -3, 0]}}
  model: {kind: model.mflm, params: {dead_zone: false}, inputs: {voltage: volts/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.node("model").warnings, 1u);
  EXPECT_EQ(events_with(o, "model: negative voltage with dead_zone: false"), 1);
  EXPECT_EQ(o.node("model").dropped, 0u) << "used, not dropped";
}

TEST(ModelWarnings, VibrationFitSaysOnceWhyAWindowCannotBeFitted) {
  const Observed o = run_pipeline(R"(
name: fit_constant
duration: 3
nodes:
  w: {kind: test.sequence, params: {t: )" + tipcast_test::yaml_list(300, [](int i) { return i * 0.01; }) +
                                  ", value: " + tipcast_test::yaml_list(300, [](int) { return 0.002; }) + R"(}}
  fit: {kind: model.vibration_fit, params: {window: 1, every: 0.5}, inputs: {deflection: w/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_TRUE(o.topic("fit/frequency").empty());
  EXPECT_GE(o.node("fit").dropped, 3u) << "each window that cannot be fitted";
  EXPECT_EQ(o.node("fit").warnings, 1u);
  EXPECT_EQ(events_with(o, "fit: a window could not be fitted (the deflection is constant)"), 1);
}

}  // namespace
