// Motor constant identification (thesis 3.7, 4.4.1): recovery of known constants from simulated
// experiments with noise, per-constant rejection of data that cannot determine them, CSV input.
#include "tipcast/models/motor_identification.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "motor_test_data.hpp"
#include "test_support.hpp"

namespace {

using namespace tipcast::models;
using motor_test_data::Plan;
using motor_test_data::TrueMotor;

const ConstantEstimate& get(const MotorIdentification& id, const char* symbol) {
  const ConstantEstimate* c = id.find(symbol);
  if (!c) throw std::runtime_error(std::string("no estimate for ") + symbol);
  return *c;
}

void expect_near_rel(const ConstantEstimate& c, double truth, double tolerance) {
  ASSERT_TRUE(c.ok()) << c.symbol << ": " << c.error;
  EXPECT_NEAR(c.value, truth, tolerance * std::abs(truth))
      << c.symbol << " = " << c.value << " +- " << c.std_error << " " << c.unit << ", true " << truth;
  EXPECT_GT(c.std_error, 0.0) << c.symbol;
  EXPECT_GT(c.samples, 0u) << c.symbol;
}

std::vector<MotorSample> without(std::vector<MotorSample> samples, MotorTest test) {
  std::erase_if(samples, [test](const MotorSample& s) { return s.test == test; });
  return samples;
}

std::vector<MotorSample> only(const std::vector<MotorSample>& samples, std::initializer_list<MotorTest> tests) {
  std::vector<MotorSample> out;
  for (const auto& s : samples) {
    if (std::find(tests.begin(), tests.end(), s.test) != tests.end()) out.push_back(s);
  }
  return out;
}

MotorData data_of(std::vector<MotorSample> samples) {
  MotorData d;
  d.source = "synthetic";
  d.samples = std::move(samples);
  return d;
}

class MotorIdentificationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { samples_ = new std::vector<MotorSample>(motor_test_data::all_tests(truth_, plan_)); }
  static void TearDownTestSuite() {
    delete samples_;
    samples_ = nullptr;
  }
  static inline TrueMotor truth_{};
  static inline Plan plan_{};
  static inline std::vector<MotorSample>* samples_ = nullptr;
};

TEST_F(MotorIdentificationTest, RecoversTheThesisConstants) {
  const MotorIdentification id = identify_motor(data_of(*samples_));
  ASSERT_EQ(id.constants.size(), 10u);
  EXPECT_TRUE(id.complete());
  expect_near_rel(get(id, "k_e"), truth_.ke, 0.01);
  expect_near_rel(get(id, "R"), truth_.r, 0.01);
  expect_near_rel(get(id, "k_i"), truth_.ki, 0.01);
  expect_near_rel(get(id, "tau_0"), motor_test_data::torque_offset(truth_), 0.05);
  expect_near_rel(get(id, "L"), truth_.l, 0.03);
  expect_near_rel(get(id, "J"), truth_.j, 0.03);
  expect_near_rel(get(id, "v"), truth_.v, 0.05);
  expect_near_rel(get(id, "T_c"), truth_.tc, 0.05);
  // The peak of a step 2 % above breakaway: k_i I_peak is T_static (1 + 2 %) by design of the
  // test, and the estimate recovers the simulated peak closely.
  const double peak_torque = truth_.ki * motor_test_data::breakaway_peak_current(truth_, plan_);
  expect_near_rel(get(id, "T_static"), peak_torque, 0.01);
  expect_near_rel(get(id, "T_static"), truth_.ts, plan_.breakaway_margin + 0.02);
  expect_near_rel(get(id, "t_stribeck"), truth_.mechanical_time_constant(), 0.05);

  std::printf("%-11s %-12s %-12s %-10s %s\n", "symbol", "estimate", "true", "std error", "error %");
  const std::pair<const char*, double> rows[] = {{"k_e", truth_.ke},
                                                 {"R", truth_.r},
                                                 {"k_i", truth_.ki},
                                                 {"tau_0", motor_test_data::torque_offset(truth_)},
                                                 {"L", truth_.l},
                                                 {"J", truth_.j},
                                                 {"v", truth_.v},
                                                 {"T_c", truth_.tc},
                                                 {"T_static", truth_.ts},
                                                 {"t_stribeck", truth_.mechanical_time_constant()}};
  for (const auto& [symbol, value] : rows) {
    const auto& c = get(id, symbol);
    std::printf("%-11s %-12.5g %-12.5g %-10.2g %+.2f\n", symbol, c.value, value, c.std_error,
                100.0 * (c.value - value) / value);
  }
}

TEST_F(MotorIdentificationTest, StandardErrorsAreHonestForTheLinearFits) {
  const MotorIdentification id = identify_motor(data_of(*samples_));
  const std::pair<const char*, double> unbiased[] = {
      {"k_e", truth_.ke}, {"R", truth_.r}, {"k_i", truth_.ki}, {"v", truth_.v}, {"T_c", truth_.tc}, {"L", truth_.l}};
  for (const auto& [symbol, value] : unbiased) {
    const auto& c = get(id, symbol);
    ASSERT_TRUE(c.ok()) << symbol;
    EXPECT_LT(std::abs(c.value - value), 4.0 * c.std_error) << symbol << " " << c.value << " +- " << c.std_error;
    EXPECT_LT(c.std_error, 0.05 * std::abs(value)) << symbol;
  }
}

TEST_F(MotorIdentificationTest, EveryConstantReportsUnitResidualAndMethod) {
  const MotorIdentification id = identify_motor(data_of(*samples_));
  for (const auto& c : id.constants) {
    EXPECT_FALSE(c.unit.empty()) << c.symbol;
    EXPECT_FALSE(c.residual_unit.empty()) << c.symbol;
    EXPECT_TRUE(std::isfinite(c.residual_rms)) << c.symbol;
    EXPECT_FALSE(c.method.empty()) << c.symbol;
  }
  EXPECT_EQ(get(id, "k_e").samples, identify_back_emf_and_resistance(*samples_).ke.samples);
  EXPECT_EQ(get(id, "J").samples, samples_->size() - without(*samples_, MotorTest::spinup).size());
}

TEST_F(MotorIdentificationTest, InductanceFromTheInitialSlopeWithoutR) {
  const auto rise = only(*samples_, {MotorTest::stall_rise});
  const ConstantEstimate l = identify_inductance(rise, nullptr);
  expect_near_rel(l, truth_.l, 0.10);
  EXPECT_NE(l.method.find("initial slope"), std::string::npos) << l.method;
  // A steady test whose R could not be determined also falls back, and says so.
  ConstantEstimate bad_r;
  bad_r.error = "no";
  const ConstantEstimate l2 = identify_inductance(rise, &bad_r);
  EXPECT_TRUE(l2.ok()) << l2.error;
  EXPECT_NE(l2.method.find("R not determined"), std::string::npos) << l2.method;
}

TEST_F(MotorIdentificationTest, InertiaWithoutFrictionNeglectsIt) {
  const MotorIdentification id = identify_motor(data_of(without(*samples_, MotorTest::no_load)));
  const auto& j = get(id, "J");
  ASSERT_TRUE(j.ok()) << j.error;
  EXPECT_NE(j.method.find("friction neglected"), std::string::npos) << j.method;
  // Neglecting T_c and v w attributes their impulse to inertia: an overestimate.
  EXPECT_GT(j.value, truth_.j);
  EXPECT_EQ(id.find("v"), nullptr);
}

TEST_F(MotorIdentificationTest, OnlyTheTestsInTheDataAreListed) {
  const MotorIdentification id = identify_motor(data_of(only(*samples_, {MotorTest::steady})));
  ASSERT_EQ(id.constants.size(), 2u);
  EXPECT_EQ(id.constants[0].symbol, "k_e");
  EXPECT_EQ(id.constants[1].symbol, "R");
  EXPECT_TRUE(id.complete());
  EXPECT_TRUE(identify_motor(data_of({})).constants.empty());
}

// ---------------------------------------------------------------- degenerate data, per constant

/// Every constant except `failing` is still estimated.
void expect_others_ok(const MotorIdentification& id, std::initializer_list<const char*> failing) {
  for (const auto& c : id.constants) {
    const bool expected_to_fail =
        std::find_if(failing.begin(), failing.end(), [&](const char* s) { return c.symbol == s; }) != failing.end();
    if (expected_to_fail) {
      EXPECT_FALSE(c.ok()) << c.symbol << " should not be determined";
      EXPECT_FALSE(std::isfinite(c.value)) << c.symbol;
    } else {
      EXPECT_TRUE(c.ok()) << c.symbol << ": " << c.error;
    }
  }
}

TEST_F(MotorIdentificationTest, SteadySamplesAtOneOperatingPointDoNotSeparateRAndKe) {
  motor_test_data::Gaussian g(7);
  const auto [i, w] = truth_.steady(3.0, 0.0);
  auto samples = without(*samples_, MotorTest::steady);
  for (int k = 0; k < 20; ++k) {
    samples.push_back(motor_test_data::sample(MotorTest::steady, motor_test_data::kNone, 3.0 + g(0.005),
                                              i + g(0.001), w + g(0.02), motor_test_data::kNone));
  }
  const MotorIdentification id = identify_motor(data_of(samples));
  expect_others_ok(id, {"k_e", "R"});
  EXPECT_NE(get(id, "R").error.find("operating point"), std::string::npos) << get(id, "R").error;
  // L falls back to the initial slope and is still estimated.
  EXPECT_NE(get(id, "L").method.find("initial slope"), std::string::npos);
}

TEST_F(MotorIdentificationTest, LockedRotorOnlyGivesRButNotKe) {
  auto steady = only(*samples_, {MotorTest::steady});
  std::erase_if(steady, [](const MotorSample& s) { return s.speed != 0.0; });
  ASSERT_GE(steady.size(), 4u);
  const SteadyStateFit fit = identify_back_emf_and_resistance(steady);
  EXPECT_FALSE(fit.ke.ok());
  EXPECT_NE(fit.ke.error.find("turning"), std::string::npos) << fit.ke.error;
  expect_near_rel(fit.resistance, truth_.r, 0.01);
}

TEST_F(MotorIdentificationTest, TooFewTorqueSamplesFailKiAndWhatNeedsIt) {
  auto samples = without(*samples_, MotorTest::torque);
  const auto torque = only(*samples_, {MotorTest::torque});
  samples.push_back(torque.front());
  samples.push_back(torque.back());
  const MotorIdentification id = identify_motor(data_of(samples));
  expect_others_ok(id, {"k_i", "tau_0", "J", "v", "T_c", "T_static"});
  EXPECT_NE(get(id, "k_i").error.find("too few samples: 2 torque samples"), std::string::npos) << get(id, "k_i").error;
  EXPECT_NE(get(id, "J").error.find("needs k_i"), std::string::npos) << get(id, "J").error;
  EXPECT_NE(get(id, "T_c").error.find("needs k_i"), std::string::npos);
  EXPECT_TRUE(get(id, "t_stribeck").ok());  // needs no k_i
}

TEST_F(MotorIdentificationTest, TorqueAtOneCurrentHasZeroVariance) {
  std::vector<MotorSample> torque(5, motor_test_data::sample(MotorTest::torque, motor_test_data::kNone,
                                                             motor_test_data::kNone, 0.1, motor_test_data::kNone, 0.01));
  const TorqueFit fit = identify_torque_constant(torque);
  EXPECT_FALSE(fit.ki.ok());
  EXPECT_NE(fit.ki.error.find("zero variance"), std::string::npos) << fit.ki.error;
}

TEST_F(MotorIdentificationTest, NoLoadAtOneSpeedDoesNotGiveViscousFriction) {
  motor_test_data::Gaussian g(11);
  const auto [i, w] = truth_.steady(4.0, 0.0);
  auto samples = without(*samples_, MotorTest::no_load);
  for (int k = 0; k < 30; ++k) {
    samples.push_back(motor_test_data::sample(MotorTest::no_load, motor_test_data::kNone, 4.0, i + g(0.001),
                                              w + g(0.02), motor_test_data::kNone));
  }
  const MotorIdentification id = identify_motor(data_of(samples));
  expect_others_ok(id, {"v", "T_c"});
  EXPECT_NE(get(id, "v").error.find("one speed"), std::string::npos) << get(id, "v").error;
  EXPECT_NE(get(id, "J").method.find("friction neglected"), std::string::npos);
}

TEST_F(MotorIdentificationTest, TimeGoingBackwardsFailsOnlyThatRecord) {
  auto samples = *samples_;
  int seen = 0;
  for (auto& s : samples) {
    if (s.test == MotorTest::stall_rise && ++seen == 10) {
      s.t = 0.0;
      s.line = 42;
    }
  }
  const MotorIdentification id = identify_motor(data_of(samples));
  expect_others_ok(id, {"L"});
  EXPECT_NE(get(id, "L").error.find("line 42: t goes backwards"), std::string::npos) << get(id, "L").error;
}

TEST_F(MotorIdentificationTest, NonFiniteOrMissingCellsFailTheirConstant) {
  auto samples = *samples_;
  for (auto& s : samples) {
    if (s.test == MotorTest::breakaway) {
      s.current = std::numeric_limits<double>::infinity();
      s.line = 7;
      break;
    }
  }
  for (auto& s : samples) {
    if (s.test == MotorTest::spinup) {
      s.speed = std::numeric_limits<double>::quiet_NaN();
      s.line = 9;
      break;
    }
  }
  const MotorIdentification id = identify_motor(data_of(samples));
  expect_others_ok(id, {"T_static", "t_stribeck", "J"});
  EXPECT_NE(get(id, "T_static").error.find("line 7: current is empty or not finite"), std::string::npos)
      << get(id, "T_static").error;
  EXPECT_NE(get(id, "J").error.find("line 9: speed"), std::string::npos) << get(id, "J").error;
}

TEST_F(MotorIdentificationTest, BreakawayRecordEndingAtThePeakHasNoDecay) {
  auto rows = only(*samples_, {MotorTest::breakaway});
  rows.resize(3);  // the rise only
  for (int k = 0; k < 5; ++k) {
    MotorSample s = rows.back();
    s.t += 0.01;
    s.current += 0.001;
    rows.push_back(s);
  }
  TorqueFit torque = identify_torque_constant(*samples_);
  const BreakawayFit fit = identify_breakaway(rows, &torque.ki);
  EXPECT_FALSE(fit.static_torque.ok());
  EXPECT_NE(fit.static_torque.error.find("peaks at the end"), std::string::npos) << fit.static_torque.error;
}

TEST_F(MotorIdentificationTest, SpinupThatDoesNotSpeedUp) {
  auto rows = only(*samples_, {MotorTest::spinup});
  for (auto& s : rows) s.speed = 3.0;
  TorqueFit torque = identify_torque_constant(*samples_);
  const ConstantEstimate j = identify_inertia(rows, &torque.ki, nullptr);
  EXPECT_FALSE(j.ok());
  EXPECT_NE(j.error.find("zero variance"), std::string::npos) << j.error;
}

TEST_F(MotorIdentificationTest, AShortStallRecordDoesNotDetermineL) {
  auto rows = only(*samples_, {MotorTest::stall_rise});
  rows.resize(3);
  SteadyStateFit steady = identify_back_emf_and_resistance(*samples_);
  const ConstantEstimate l = identify_inductance(rows, &steady.resistance);
  EXPECT_FALSE(l.ok());
  EXPECT_NE(l.error.find("too few samples"), std::string::npos) << l.error;
}

// ---------------------------------------------------------------- CSV

TEST(MotorCsv, RoundTripGivesTheSameEstimates) {
  const auto samples = motor_test_data::all_tests();
  const MotorData parsed = parse_motor_csv(motor_test_data::to_csv(samples, "# comment\n\n"), "x.csv");
  ASSERT_EQ(parsed.samples.size(), samples.size());
  EXPECT_EQ(parsed.samples.front().line, 4u);  // comment, blank line, header
  EXPECT_EQ(parsed.count(MotorTest::torque), 24u);
  const auto a = identify_motor(data_of(samples)), b = identify_motor(parsed);
  ASSERT_EQ(a.constants.size(), b.constants.size());
  for (std::size_t k = 0; k < a.constants.size(); ++k) {
    EXPECT_NEAR(a.constants[k].value, b.constants[k].value, 1e-4 * std::abs(a.constants[k].value))
        << a.constants[k].symbol;
  }
}

TEST(MotorCsv, ColumnsInAnyOrderWithEmptyCellsAndQuotes) {
  const MotorData d = parse_motor_csv(
      "\xEF\xBB\xBF" "current, speed ,test,torque,voltage,t,extra\r\n"
      "0.5,,torque,0.06,,,x\n"
      "\"0.25\",10,\"steady\",,2.5,,\n",
      "y.csv");
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.samples[0].test, MotorTest::torque);
  EXPECT_DOUBLE_EQ(d.samples[0].current, 0.5);
  EXPECT_DOUBLE_EQ(d.samples[0].torque, 0.06);
  EXPECT_TRUE(std::isnan(d.samples[0].speed));
  EXPECT_EQ(d.samples[1].test, MotorTest::steady);
  EXPECT_DOUBLE_EQ(d.samples[1].voltage, 2.5);
  EXPECT_EQ(d.samples[1].line, 3u);
}

void expect_error(const std::string& text, const std::string& expected) {
  try {
    parse_motor_csv(text, "bad.csv");
    ADD_FAILURE() << "no error for: " << text;
  } catch (const MotorDataError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

TEST(MotorCsv, MalformedInputNamesFileAndLine) {
  const std::string header = "test,t,voltage,current,speed,torque\n";
  expect_error(header + "steady,,1,0.2,3,\nsprint,,1,0.2,3,\n", "bad.csv:3: unknown test 'sprint' (expected one of steady");
  expect_error(header + "steady,,1,abc,3,\n", "bad.csv:2: column 'current': 'abc' is not a number");
  expect_error(header + "steady,,1,0.2,3\n", "bad.csv:2: expected 6 cells as in the header, found 5");
  expect_error("# x\ntest,t,voltage,current\n", "bad.csv:2: missing column 'speed', 'torque'");
  expect_error("test,t,t,voltage,current,speed,torque\n", "bad.csv:1: column 't' appears twice");
  expect_error(header + "steady,,\"1,0.2,3,\n", "bad.csv:2: unterminated");
  expect_error("", "bad.csv: no header row");
  // nan and inf are numbers; the estimation rejects them.
  EXPECT_EQ(parse_motor_csv(header + "steady,,nan,inf,3,\n", "ok.csv").samples.size(), 1u);
}

TEST(MotorCsv, UnreadableFile) {
  EXPECT_THROW(read_motor_csv("/nonexistent/motor.csv"), MotorDataError);
  tipcast_test::TempDir dir;
  try {
    read_motor_csv(dir.path().string());
    ADD_FAILURE();
  } catch (const MotorDataError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos);
  }
}

// ---------------------------------------------------------------- the example file

// Regenerate with TIPCAST_WRITE_MOTOR_EXAMPLE=pipelines/data/motor_identification_example.csv
//   build/tests/models_motor_identification_test --gtest_filter='MotorExample.*'
TEST(MotorExample, IdentifiesCompletelyAndCloseToTheTruth) {
  const Plan plan = Plan::example();
  if (const char* path = std::getenv("TIPCAST_WRITE_MOTOR_EXAMPLE")) {
    std::ofstream(path) << motor_test_data::to_csv(
        motor_test_data::all_tests(TrueMotor{}, plan),
        "# Synthetic DC motor test data for `tipcast identify motor` (thesis 3.7, Table 4.4 constants,\n"
        "# J = 0.0277 kg m^2), generated by tests/plugins/models/motor_identification_test.cpp\n"
        "# (MotorExample) with seed 2026. SI units; speed and torque at the motor shaft.\n");
  }
  const MotorData d = read_motor_csv((tipcast_test::source_dir() / "pipelines/data/motor_identification_example.csv").string());
  EXPECT_LE(d.samples.size(), 400u);
  const MotorIdentification id = identify_motor(d);
  ASSERT_EQ(id.constants.size(), 10u);
  EXPECT_TRUE(id.complete());
  const TrueMotor t;
  expect_near_rel(get(id, "k_e"), t.ke, 0.02);
  expect_near_rel(get(id, "R"), t.r, 0.02);
  expect_near_rel(get(id, "k_i"), t.ki, 0.02);
  expect_near_rel(get(id, "L"), t.l, 0.08);
  expect_near_rel(get(id, "J"), t.j, 0.08);
  expect_near_rel(get(id, "v"), t.v, 0.10);
  expect_near_rel(get(id, "T_c"), t.tc, 0.10);
  expect_near_rel(get(id, "T_static"), t.ts, 0.06);
  expect_near_rel(get(id, "t_stribeck"), t.mechanical_time_constant(), 0.10);
}

}  // namespace
