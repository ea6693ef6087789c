// `tipcast identify motor FILE.csv [--json]`: table, JSON, exit status 0 / 1 / 2.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "motor_test_data.hpp"
#include "test_support.hpp"

namespace {

using tipcast::models::MotorSample;
using tipcast::models::MotorTest;
using tipcast_test::run_tipcast;

class IdentifyCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { csv_ = new std::string(motor_test_data::to_csv(motor_test_data::all_tests())); }
  static void TearDownTestSuite() {
    delete csv_;
    csv_ = nullptr;
  }
  std::string write(const std::string& text, const std::string& name = "motor.csv") {
    const auto path = dir_ / name;
    tipcast_test::write_file(path, text);
    return path.string();
  }
  static inline std::string* csv_ = nullptr;
  tipcast_test::TempDir dir_;
};

TEST_F(IdentifyCli, PrintsTheConstantsAndExitsZero) {
  const std::string file = write(*csv_);
  const auto r = run_tipcast({"identify", "motor", file});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* text : {"back-EMF constant", "k_e", "0.48", "armature resistance", "4.3", "k_i", "0.129",
                           "armature inductance", "motor inertia", "kg m^2", "Coulomb friction torque", "T_static",
                           "Stribeck decay time", "std error", "samples"}) {
    EXPECT_NE(r.out.find(text), std::string::npos) << text << "\n" << r.out;
  }
  EXPECT_EQ(r.out.find("not determined"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_F(IdentifyCli, JsonParsesWithEveryConstant) {
  const auto r = run_tipcast({"identify", "motor", write(*csv_), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["complete"].get<bool>());
  const auto samples = motor_test_data::all_tests();
  EXPECT_EQ(j["rows"].get<std::size_t>(), samples.size());
  EXPECT_EQ(j["tests"]["steady"].get<std::size_t>(),
            static_cast<std::size_t>(std::count_if(samples.begin(), samples.end(), [](const MotorSample& s) {
              return s.test == MotorTest::steady;
            })));
  ASSERT_EQ(j["constants"].size(), 10u);
  for (const auto& c : j["constants"]) {
    EXPECT_TRUE(c["value"].is_number()) << c.dump();
    EXPECT_TRUE(c["std_error"].is_number()) << c.dump();
    EXPECT_TRUE(c["error"].is_null()) << c.dump();
    EXPECT_GT(c["samples"].get<int>(), 0);
  }
  const auto& ke = j["constants"][0];
  EXPECT_EQ(ke["symbol"], "k_e");
  EXPECT_EQ(ke["unit"], "V s/rad");
  EXPECT_NEAR(ke["value"].get<double>(), 0.482, 0.005);
}

TEST_F(IdentifyCli, MalformedRowIsExitTwoWithFileAndLine) {
  std::string text = *csv_;
  // Line 5 (header is line 1): a non-numeric current.
  std::size_t pos = 0;
  for (int k = 0; k < 4; ++k) pos = text.find('\n', pos) + 1;
  text.insert(pos, "steady,,1.0,lots,2.0,\n");
  const std::string file = write(text);
  const auto r = run_tipcast({"identify", "motor", file});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(file + ":5: column 'current': 'lots' is not a number"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;

  const std::string unknown = write("test,t,voltage,current,speed,torque\nwarmup,0,1,0.1,0,\n", "unknown.csv");
  const auto u = run_tipcast({"identify", "motor", unknown, "--json"});
  EXPECT_EQ(u.exit_code, 2);
  EXPECT_NE(u.err.find(unknown + ":2: unknown test 'warmup'"), std::string::npos) << u.err;

  const auto h = run_tipcast({"identify", "motor", write("test,voltage,current\n", "header.csv")});
  EXPECT_EQ(h.exit_code, 2);
  EXPECT_NE(h.err.find(":1: missing column 't', 'speed', 'torque'"), std::string::npos) << h.err;
}

TEST_F(IdentifyCli, TooLittleDataIsExitOneNamingTheConstant) {
  // Two torque rows only: k_i is not determined, nor what needs it; the rest is still printed.
  std::string text;
  int torque_rows = 0;
  std::size_t pos = 0;
  while (pos < csv_->size()) {
    const std::size_t end = csv_->find('\n', pos) + 1;
    const std::string line = csv_->substr(pos, end - pos);
    pos = end;
    if (line.rfind("torque,", 0) == 0 && ++torque_rows > 2) continue;
    text += line;
  }
  const auto r = run_tipcast({"identify", "motor", write(text)});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("k_i (torque constant): too few samples: 2 torque samples"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("J (motor inertia): needs k_i"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("armature resistance"), std::string::npos);
  EXPECT_NE(r.out.find("4.3"), std::string::npos);  // R still estimated
  EXPECT_NE(r.err.find("could not be determined: k_i tau_0 J v T_c T_static"), std::string::npos) << r.err;

  const auto j = run_tipcast({"identify", "motor", write(text), "--json"});
  EXPECT_EQ(j.exit_code, 1);
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_FALSE(doc["complete"].get<bool>());
  for (const auto& c : doc["constants"]) {
    if (c["symbol"] == "k_i") {
      EXPECT_TRUE(c["value"].is_null());
      EXPECT_NE(c["error"].get<std::string>().find("too few"), std::string::npos);
    }
    if (c["symbol"] == "R") {
      EXPECT_TRUE(c["value"].is_number());
    }
  }

  const auto empty = run_tipcast({"identify", "motor", write("test,t,voltage,current,speed,torque\n", "empty.csv")});
  EXPECT_EQ(empty.exit_code, 1);
  EXPECT_NE(empty.err.find("no data rows"), std::string::npos) << empty.err;
}

TEST_F(IdentifyCli, MissingFileAndBadUsageAreExitTwo) {
  const auto missing = run_tipcast({"identify", "motor", (dir_ / "nope.csv").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("nope.csv: cannot open"), std::string::npos) << missing.err;
  EXPECT_EQ(run_tipcast({"identify", "motor", dir_.path().string()}).exit_code, 2);
  EXPECT_EQ(run_tipcast({"identify", "motor"}).exit_code, 2);
  EXPECT_EQ(run_tipcast({"identify"}).exit_code, 2);
  EXPECT_EQ(run_tipcast({"identify", "gearbox", "x.csv"}).exit_code, 2);
  EXPECT_EQ(run_tipcast({"identify", "motor", write(*csv_), "--frobnicate"}).exit_code, 2);
}

TEST_F(IdentifyCli, HelpDocumentsTheColumns) {
  const auto r = run_tipcast({"identify", "motor", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* text : {"test,t,voltage", "steady", "torque", "stall_rise", "spinup", "no_load", "breakaway",
                           "rad/s", "N m", "Exit status"}) {
    EXPECT_NE(r.out.find(text), std::string::npos) << text << "\n" << r.out;
  }
}

TEST_F(IdentifyCli, TheExampleFileIdentifies) {
  const auto file = tipcast_test::source_dir() / "pipelines/data/motor_identification_example.csv";
  const auto r = run_tipcast({"identify", "motor", file.string()});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("motor inertia"), std::string::npos) << r.out;
}

}  // namespace
