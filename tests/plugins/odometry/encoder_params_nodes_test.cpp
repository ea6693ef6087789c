// odometry.encoder's parameters are EncoderParams' fields (issue 18): a pipeline gets the
// library's refusal of a combination that cannot work, naming the parameter.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "harness.hpp"

namespace {

using ::testing::HasSubstr;

std::string encoder_pipeline(const std::string& params) {
  return "duration: 1\nnodes:\n"
         "  src: {kind: test.sequence, params: {type: count, t: [0, 0.1], value: [0, 1]}}\n"
         "  enc: {kind: odometry.encoder, params: {" + params + "}, inputs: {count: src/out}}\n";
}

TEST(EncoderParamsNode, AOneBitCounterIsRefusedNamingCounterBits) {
  const std::string errors = tipcast_test::build_errors(encoder_pipeline("counter_bits: 1"));
  EXPECT_THAT(errors, HasSubstr("parameter 'enc.counter_bits' must be 0 or at least 2")) << errors;
  EXPECT_EQ(tipcast_test::build_errors(encoder_pipeline("counter_bits: 2")), "");
}

}  // namespace
