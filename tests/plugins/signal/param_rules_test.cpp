// The signal family's cross-field parameter rules (issue 18): each is a validate() of the
// described struct, so a library user (check_fields, the constructors) and a pipeline get
// the same refusal, and the pipeline's error names the offending parameter.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "harness.hpp"
#include "tipcast/signal/delay_estimator.hpp"
#include "tipcast/signal/walking_bias.hpp"

namespace {

using namespace tipcast;
using namespace tipcast::signal;
using tipcast_test::build_errors;
using ::testing::HasSubstr;

/// A pipeline with one node `n` of `kind` fed by an empty test.sequence of `type`.
std::string one_node(const std::string& kind, const std::string& params, const std::string& inputs,
                     const std::string& type = "scalar") {
  return "duration: 1\nnodes:\n"
         "  src: {kind: test.sequence, params: {type: " + type + ", t: [], value: []}}\n"
         "  n: {kind: " + kind + ", params: {" + params + "}, inputs: {" + inputs + "}}\n";
}

TEST(SignalParamRules, SavitzkyGolayOrderMustBeBelowTheWindow) {
  const std::string errors = build_errors(one_node("signal.savitzky_golay", "window: 5, order: 5", "in: src/out"));
  EXPECT_THAT(errors, HasSubstr("parameter 'n.order' must be below window")) << errors;
  EXPECT_EQ(build_errors(one_node("signal.savitzky_golay", "window: 5, order: 4", "in: src/out")), "");
  // The window's default (51) counts too: order 20 is below it.
  EXPECT_EQ(build_errors(one_node("signal.savitzky_golay", "order: 20", "in: src/out")), "");
}

TEST(SignalParamRules, WalkingBiasStepMustNotExceedTheWindow) {
  WalkingBiasParams p;
  p.window = 10;
  p.step = 11;
  const auto problem = check_fields(p);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "step");
  EXPECT_THROW(WalkingBiasRemover{p}, std::invalid_argument);
  p.step = 10;
  EXPECT_FALSE(check_fields(p));

  const std::string errors = build_errors(one_node("signal.walking_bias", "window: 10, step: 11", "in: src/out"));
  EXPECT_THAT(errors, HasSubstr("parameter 'n.step' must not exceed window")) << errors;
  EXPECT_EQ(build_errors(one_node("signal.walking_bias", "window: 10, step: 10", "in: src/out")), "");
}

TEST(SignalParamRules, DelayEstimatorNeedsAnIntervalOfAtMostMaxLags) {
  DelayEstimatorParams p;
  p.max_delay = p.min_delay;
  auto problem = check_fields(p);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "max_delay");
  // Each bound alone is in range (-10 to 10 s, steps from 1 us): 20 s in 1 us steps are 2e7 lags.
  p = {};
  p.min_delay = -10;
  p.max_delay = 10;
  p.resolution = 1e-6;
  problem = check_fields(p);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "resolution");
  EXPECT_THROW(DelayEstimator{p}, std::invalid_argument);
  p.resolution = 2e-4;  // 100001 lags: one too many
  EXPECT_EQ(p.lag_count(), DelayEstimatorParams::kMaxLags + 1);
  EXPECT_TRUE(check_fields(p));
  p.resolution = 20.0 / (DelayEstimatorParams::kMaxLags - 1);
  EXPECT_FALSE(check_fields(p));

  const std::string inputs = "reference: src/out, delayed: src/out";
  std::string errors = build_errors(one_node("signal.xcorr_delay", "min_delay: 0.2, max_delay: 0.1", inputs));
  EXPECT_THAT(errors, HasSubstr("parameter 'n.max_delay' must exceed min_delay")) << errors;
  errors = build_errors(one_node("signal.xcorr_delay", "min_delay: -10, max_delay: 10, resolution: 0.0001", inputs));
  EXPECT_THAT(errors, HasSubstr("parameter 'n.resolution' gives more than 100000 lags")) << errors;
  EXPECT_EQ(build_errors(one_node("signal.xcorr_delay", "min_delay: 0.05, max_delay: 0.15", inputs)), "");
}

}  // namespace
