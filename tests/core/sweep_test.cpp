// tipcast/sweep.hpp: --grid parsing, grid expansion, summary.csv and summary.md.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "tipcast/message_codec.hpp"
#include "tipcast/sweep.hpp"

using namespace tipcast;
using ::testing::HasSubstr;

namespace {

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out(1);
  for (char c : row) {
    if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

EvalMetrics metrics(double rmse, double max_abs, std::int64_t n, double rms_truth) {
  EvalMetrics m;
  m.rmse_m = rmse;
  m.max_abs_m = max_abs;
  m.n = n;
  m.rms_truth_m = rms_truth;
  return m;
}

std::vector<GridAxis> axes() { return {{"args.payload", {"0", "0.5"}}, {"args.voltage", {"2.68", "3.5"}}}; }

std::vector<SweepRun> runs() {
  std::vector<SweepRun> out;
  SweepRun a;
  a.values = {"0", "2.68"};
  a.ok = true;
  a.metrics["eval_mbp"] = metrics(0.001234, 0.0045, 1000, 0.01);
  a.metrics["eval_ekf4_mbp"] = metrics(0.0005, 0.002, 1000, 0.01);
  out.push_back(a);
  SweepRun b;
  b.values = {"0", "3.5"};
  b.ok = false;
  b.error = "node 'rig' failed, badly";
  out.push_back(b);
  SweepRun c;
  c.values = {"0.5", "2.68"};
  c.ok = true;
  c.metrics["eval_mbp"] = metrics(0.003, 0.01, 900, 0.02);
  c.metrics["eval_ekf4_mbp"] = metrics(0.0015, 0.004, 900, 0.02);
  out.push_back(c);
  return out;
}

}  // namespace

TEST(CoreSweep, ParseGridAxis) {
  GridAxis axis;
  ASSERT_EQ(parse_grid_axis("args.payload=0,0.25,0.5", axis), std::nullopt);
  EXPECT_EQ(axis.key, "args.payload");
  EXPECT_EQ(axis.values, (std::vector<std::string>{"0", "0.25", "0.5"}));
  ASSERT_EQ(parse_grid_axis("fusion.type=3", axis), std::nullopt);
  EXPECT_EQ(axis.key, "fusion.type");
  EXPECT_EQ(axis.values, std::vector<std::string>{"3"});  // earlier values are replaced
  ASSERT_EQ(parse_grid_axis("a.b=x=y,z", axis), std::nullopt);
  EXPECT_EQ(axis.key, "a.b");
  EXPECT_EQ(axis.values, (std::vector<std::string>{"x=y", "z"}));

  for (const char* bad : {"args.payload", "=1,2"}) {
    auto why = parse_grid_axis(bad, axis);
    ASSERT_TRUE(why.has_value()) << bad;
    EXPECT_THAT(*why, HasSubstr("expected KEY=V1,V2,..."));
  }
  for (const char* bad : {"a.b=", "a.b=1,,2", "a.b=1,", "a.b=,1"}) {
    auto why = parse_grid_axis(bad, axis);
    ASSERT_TRUE(why.has_value()) << bad;
    EXPECT_THAT(*why, HasSubstr("empty value"));
    EXPECT_THAT(*why, HasSubstr(bad));
  }
}

TEST(CoreSweep, GridCombinationsFirstAxisSlowest) {
  const std::vector<GridAxis> grid = {{"a", {"1", "2"}}, {"b", {"x", "y", "z"}}};
  const std::vector<std::vector<std::string>> expected = {{"1", "x"}, {"1", "y"}, {"1", "z"},
                                                          {"2", "x"}, {"2", "y"}, {"2", "z"}};
  EXPECT_EQ(grid_combinations(grid), expected);
  const std::vector<GridAxis> three = {{"a", {"1", "2"}}, {"b", {"x"}}, {"c", {"p", "q"}}};
  EXPECT_EQ(grid_combinations(three),
            (std::vector<std::vector<std::string>>{{"1", "x", "p"}, {"1", "x", "q"}, {"2", "x", "p"}, {"2", "x", "q"}}));
  EXPECT_EQ(grid_combinations({}), std::vector<std::vector<std::string>>{{}});  // one run, no values
  EXPECT_EQ(grid_combinations({{"a", {"1"}}, {"b", {}}}).size(), 0u);
  std::vector<GridAxis> big = {{"a", {"1", "2", "3"}}, {"b", {"1", "2", "3", "4"}}, {"c", {"1", "2", "3", "4", "5"}}};
  EXPECT_EQ(grid_combinations(big).size(), 60u);
}

TEST(CoreSweep, SummaryCsvColumnsPerContract) {
  const auto csv = lines(sweep_summary_csv(axes(), runs()));
  ASSERT_EQ(csv.size(), 1u + 2u + 1u + 2u);
  // The grid values, then eval,rmse_m,max_abs_m,n,rms_truth_m (docs/recording-format.md#sweep-summaries), then status.
  EXPECT_EQ(csv[0], "args.payload,args.voltage,eval,rmse_m,max_abs_m,n,rms_truth_m,status");
  EXPECT_EQ(csv[1], "0,2.68,eval_ekf4_mbp,5e-04,0.002,1000,0.01,ok");  // eval nodes sorted by name; shortest text
  EXPECT_EQ(csv[2], "0,2.68,eval_mbp,0.001234,0.0045,1000,0.01,ok");
  EXPECT_EQ(csv[3], "0,3.5,,,,,,\"failed: node 'rig' failed, badly\"");
  EXPECT_EQ(csv[4], "0.5,2.68,eval_ekf4_mbp,0.0015,0.004,900,0.02,ok");
  EXPECT_EQ(csv[5], "0.5,2.68,eval_mbp,0.003,0.01,900,0.02,ok");
  for (std::size_t i = 1; i < csv.size(); ++i) {
    if (i == 3) continue;  // the quoted comma
    EXPECT_EQ(cells(csv[i]).size(), cells(csv[0]).size()) << csv[i];
  }
  // Metrics are written exactly (shortest round-trip text).
  SweepRun exact;
  exact.values = {"1", "2"};
  exact.ok = true;
  exact.metrics["e"] = metrics(0.1 + 0.2, 1.0 / 3.0, 1, 2e-300);
  const auto row = lines(sweep_summary_csv(axes(), {exact})).at(1);
  EXPECT_EQ(cells(row).at(3), format_double(0.1 + 0.2));
  EXPECT_EQ(std::stod(cells(row).at(4)), 1.0 / 3.0);
}

TEST(CoreSweep, SummaryCsvQuotesAndEmptyRuns) {
  SweepRun quoted;
  quoted.values = {"a,b", "say \"hi\""};
  quoted.ok = true;  // but no eval nodes
  const auto csv = lines(sweep_summary_csv({{"k,1", {}}, {"k2", {}}}, {quoted}));
  EXPECT_EQ(csv[0], "\"k,1\",k2,eval,rmse_m,max_abs_m,n,rms_truth_m,status");
  EXPECT_EQ(csv[1], "\"a,b\",\"say \"\"hi\"\"\",,,,,,ok (no eval nodes)");
}

TEST(CoreSweep, SummaryMarkdownLikeThesisTable) {
  const std::string md = sweep_summary_markdown("compare_predictors sweep", axes(), runs());
  const auto l = lines(md);
  ASSERT_GE(l.size(), 10u);
  EXPECT_EQ(l[0], "# compare_predictors sweep");
  EXPECT_EQ(l[1], "");
  EXPECT_THAT(l[2], HasSubstr("in mm"));
  EXPECT_EQ(l[4],
            "| args.payload | args.voltage | eval_ekf4_mbp RMSE (mm) | eval_ekf4_mbp max (mm) | eval_mbp RMSE (mm) | "
            "eval_mbp max (mm) |");
  EXPECT_EQ(l[5], "| --- | --- | ---: | ---: | ---: | ---: |");
  EXPECT_EQ(l[6], "| 0 | 2.68 | 0.500 | 2.000 | 1.234 | 4.500 |");
  EXPECT_EQ(l[7], "| 0 | 3.5 | failed | | failed | |");
  EXPECT_EQ(l[8], "| 0.5 | 2.68 | 1.500 | 4.000 | 3.000 | 10.000 |");
  // Mean RMSE over the runs that have a value: (0.5 + 1.5) / 2 and (1.234 + 3) / 2 mm.
  EXPECT_EQ(l[9], "| **mean RMSE** | | **1.000** | | **2.117** | |");
  EXPECT_THAT(md, HasSubstr("1 of 3 runs failed; see summary.csv."));
  // Every table row has as many cells as the header.
  const auto bars = [](const std::string& s) { return std::count(s.begin(), s.end(), '|'); };
  for (std::size_t i = 5; i <= 9; ++i) EXPECT_EQ(bars(l[i]), bars(l[4])) << l[i];
}

TEST(CoreSweep, SummaryMarkdownWithoutFailures) {
  auto all = runs();
  all.erase(all.begin() + 1);
  const std::string md = sweep_summary_markdown("t", axes(), all);
  EXPECT_EQ(md.find("failed"), std::string::npos);
  // An eval node missing from one run shows '-' there and is averaged over the others.
  all[1].metrics.erase("eval_mbp");
  const auto l = lines(sweep_summary_markdown("t", axes(), all));
  EXPECT_EQ(l[7], "| 0.5 | 2.68 | 1.500 | 4.000 | - | - |");
  EXPECT_EQ(l[8], "| **mean RMSE** | | **1.000** | | **1.234** | |");
}
