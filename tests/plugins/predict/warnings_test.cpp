// What the predictors say when they publish nothing or drop input (issue 16, item 4): each
// cause once, as a warning (an event attributed to the node and a count in its `warnings`),
// the drops in `dropped`.
#include <gtest/gtest.h>

#include <string>

#include "harness.hpp"

namespace {

using tipcast_test::Observed;
using tipcast_test::run_pipeline;
using tipcast_test::yaml_list;

using tipcast_test::events_with;

/// 3 s of displacement at 100 Hz and a camera that never publishes (a tracker that never
/// learned its rest column): model_based has nothing to start a prediction from.
TEST(PredictorWarnings, ModelBasedWithoutACameraDeflectionSaysSoOnce) {
  const Observed o = run_pipeline(R"(
name: silent_camera
duration: 3
nodes:
  cam: {kind: test.sequence, params: {t: [], value: []}}
  disp: {kind: test.sequence, params: {t: )" + yaml_list(300, [](int i) { return i * 0.01; }) +
                                  ", value: " + yaml_list(300, [](int) { return 0.0; }) + R"(}}
  pred: {kind: predict.model_based, inputs: {camera: cam/out, displacement: disp/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_TRUE(o.topic("pred/prediction").empty());
  EXPECT_EQ(events_with(o, "pred: nothing predicted after 1 s of input: no camera deflection has arrived"), 1);
  EXPECT_EQ(events_with(o, "set its x_rest"), 1);
  EXPECT_EQ(o.node("pred").warnings, 1u) << "said once, not per sample";
}

TEST(PredictorWarnings, ModelBasedWithACameraSaysNothing) {
  const Observed o = run_pipeline(R"(
name: camera_ok
duration: 3
nodes:
  cam: {kind: test.sequence, params: {t: )" + yaml_list(150, [](int i) { return i * 0.02; }) +
                                  ", value: " + yaml_list(150, [](int) { return 0.001; }) + R"(}}
  pred: {kind: predict.model_based, inputs: {camera: cam/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.topic("pred/prediction").size(), 150u);
  EXPECT_EQ(o.node("pred").warnings, 0u);
}

TEST(PredictorWarnings, ModelBasedDropsDisplacementOutOfOrderCountedAndSaidOnce) {
  const Observed o = run_pipeline(R"(
name: disorder
duration: 1
nodes:
  cam: {kind: test.sequence, params: {t: [0.0], value: [0.001]}}
  disp: {kind: test.sequence, params: {t: [0.1, 0.2, 0.15, 0.3, 0.25, 0.4], t_avail: [0.1, 0.2, 0.2, 0.3, 0.3, 0.4], value: [0, 0, 0, 0, 0, 0]}}
  pred: {kind: predict.model_based, inputs: {camera: cam/out, displacement: disp/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.node("pred").dropped, 2u);
  EXPECT_EQ(o.node("pred").warnings, 1u);
  EXPECT_EQ(events_with(o, "pred: displacement samples not later than the previous one are dropped"), 1);
}

TEST(PredictorWarnings, APayloadOutsideTheD12TableIsSaidOnce) {
  const std::string camera = "{t: " + yaml_list(50, [](int i) { return i * 0.02; }) + ", value: " + yaml_list(50, [](int) { return 0.0; }) + "}";
  const Observed o = run_pipeline(R"(
name: heavy
duration: 1
nodes:
  cam: {kind: test.sequence, params: )" + camera + R"(}
  pred: {kind: predict.model_based, params: {payload: 0.1}, inputs: {camera: cam/out}}
  inside: {kind: predict.model_based, params: {payload: 0.06}, inputs: {camera: cam/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.node("pred").warnings, 1u);
  EXPECT_EQ(events_with(o, "pred: beam + payload 0.207 kg is outside D.12's frequency table (0.107 to 0.167 kg"), 1);
  EXPECT_EQ(o.node("inside").warnings, 0u);
  EXPECT_EQ(o.topic("pred/prediction").size(), 50u) << "the prediction goes on, with the frequency extrapolated";
}

TEST(PredictorWarnings, EkfModelBasedDropsOlderEstimatesCountedAndSaidOnce) {
  const Observed o = run_pipeline(R"(
name: estimates
duration: 1
nodes:
  est: {kind: test.sequence, params: {type: estimate, t: [0.1, 0.2, 0.15, 0.3, 0.12], t_avail: [0.1, 0.2, 0.2, 0.3, 0.3], value: [0, 0, 0, 0, 0]}}
  pred: {kind: predict.ekf_model_based, inputs: {estimate: est/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.topic("pred/prediction").size(), 3u);
  EXPECT_EQ(o.node("pred").dropped, 2u);
  EXPECT_EQ(o.node("pred").warnings, 1u);
  EXPECT_EQ(events_with(o, "pred: estimates older than the previous one are dropped"), 1);
}

TEST(PredictorWarnings, EkfModelBasedWithVoltageButNoEstimateSaysSoOnce) {
  const Observed o = run_pipeline(R"(
name: no_estimate
duration: 3
nodes:
  est: {kind: test.sequence, params: {type: estimate, t: [], value: []}}
  volts: {kind: test.sequence, params: {t: )" + yaml_list(300, [](int i) { return i * 0.01; }) +
                                  ", value: " + yaml_list(300, [](int i) { return i % 2 ? 2.0 : -2.0; }) + R"(}}
  pred: {kind: predict.ekf_model_based, inputs: {estimate: est/out, voltage: volts/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_TRUE(o.topic("pred/prediction").empty());
  EXPECT_EQ(o.node("pred").warnings, 1u);
  EXPECT_EQ(events_with(o, "pred: nothing predicted after 1 s of input: no estimate has arrived"), 1);
}

// An accelerometer that never sends: predict.modal steps on the other inputs' clock after
// accel_timeout (issue 19) and says so once, instead of predicting nothing.
TEST(PredictorWarnings, ModalWithoutAnAccelerometerSaysSoOnce) {
  const Observed o = run_pipeline(R"(
name: no_accel
duration: 3
nodes:
  acc: {kind: test.sequence, params: {type: vector3, t: [], value: []}}
  pos: {kind: test.sequence, params: {t: )" + yaml_list(300, [](int i) { return i * 0.01; }) +
                                  ", value: " + yaml_list(300, [](int) { return 0.0; }) + R"(}}
  pred: {kind: predict.modal, params: {warn_after: 2}, inputs: {accel: acc/out, position: pos/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_FALSE(o.topic("pred/prediction").empty());
  EXPECT_EQ(o.node("pred").warnings, 1u);
  EXPECT_EQ(events_with(o, "pred: no accelerometer sample for accel_timeout (0.1 s): the filter steps on the other inputs' clock without one"), 1);
  EXPECT_EQ(events_with(o, "nothing predicted"), 0);
}

TEST(PredictorWarnings, ModalDropsAccelerometerSamplesOutOfOrderCountedAndSaidOnce) {
  const Observed o = run_pipeline(R"(
name: accel_disorder
duration: 1
nodes:
  acc: {kind: test.sequence, params: {type: vector3, t: [0.001, 0.002, 0.0015, 0.003, 0.001, 0.004], t_avail: [0.001, 0.002, 0.002, 0.003, 0.003, 0.004], value: [0, 0, 0, 0, 0, 0]}}
  pos: {kind: test.sequence, params: {t: [0.001], value: [0]}}
  pred: {kind: predict.modal, inputs: {accel: acc/out, position: pos/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.node("pred").dropped, 2u);
  EXPECT_EQ(o.node("pred").warnings, 1u);
  EXPECT_EQ(events_with(o, "pred: accelerometer samples not later than the previous one are dropped"), 1);
}

}  // namespace
