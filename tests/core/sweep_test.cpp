// tipcast/sweep.hpp: --grid parsing, grid expansion, summary.csv and summary.md.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

namespace {

std::vector<std::string> errors_of(const std::string& text) {
  Diagnostics diags;
  parse_sweep_cases(text, "cases.yaml", diags);
  std::vector<std::string> out;
  for (const auto& d : diags.items()) out.push_back(d.str());
  return out;
}

}  // namespace

TEST(CoreSweep, CasesFileIsAListOfNamedOverrides) {
  Diagnostics diags;
  const auto cases = parse_sweep_cases(R"(# two variants
- name: light
  set: {rig.platform_mass: 0.9, args.payload: 0}
- name: halt
  set:
    rig.disturbances: [{kind: halt, t: 4, duration: 2}]
    rig.voltage_profile: [1, 2.0, 5, -2.0]
    rig.drive: step
- name: nominal
)",
                                       "cases.yaml", diags);
  ASSERT_TRUE(diags.empty()) << diags.str();
  ASSERT_EQ(cases.size(), 3u);
  EXPECT_EQ(cases[0].name, "light");
  EXPECT_EQ(cases[0].sets, (std::vector<std::string>{"rig.platform_mass=0.9", "args.payload=0"}));
  EXPECT_EQ(cases[0].pos.line, 2);
  EXPECT_EQ(cases[1].name, "halt");
  // A list or map value is passed on as flow YAML, which --set reads back as YAML.
  EXPECT_EQ(cases[1].sets, (std::vector<std::string>{"rig.disturbances=[{kind: halt, t: 4, duration: 2}]",
                                                     "rig.voltage_profile=[1, 2.0, 5, -2.0]", "rig.drive=step"}));
  ASSERT_EQ(cases[1].set_pos.size(), 3u);
  EXPECT_EQ(cases[1].set_pos[2].line, 8);
  EXPECT_EQ(cases[1].set_pos[2].column, 5);
  EXPECT_TRUE(cases[2].sets.empty());  // a case with no overrides: the pipeline as written
}

TEST(CoreSweep, BadCasesFilesAreRefusedWithTheirLine) {
  EXPECT_EQ(errors_of("name: a\nset: {x.y: 1}\n"),
            std::vector<std::string>{"cases.yaml:1:1: error: a cases file is a list of {name: NAME, set: {KEY: VALUE, ...}}"});
  EXPECT_EQ(errors_of("[]\n"), std::vector<std::string>{"cases.yaml:1:1: error: the cases file has no cases"});
  EXPECT_EQ(errors_of("- {name: a}\n- {set: {rig.x: 1}}\n"),
            std::vector<std::string>{"cases.yaml:2:3: error: a case needs a name"});
  EXPECT_EQ(errors_of("- {name: a}\n- {name: b}\n- name: a\n"),
            std::vector<std::string>{"cases.yaml:3:9: error: duplicate case name 'a' (first at line 1)"});
  EXPECT_EQ(errors_of("- name: a\n  set: {rig: 1, args.seed: 2, .x: 3}\n"),
            (std::vector<std::string>{"cases.yaml:2:9: error: set 'rig': expected NODE.PARAM or args.NAME",
                                      "cases.yaml:2:31: error: set '.x': expected NODE.PARAM or args.NAME"}));
  EXPECT_EQ(errors_of("- name: a\n  set: {rig.x: 1, rig.x: 2}\n"),
            std::vector<std::string>{"cases.yaml:2:19: error: set 'rig.x' is given twice in case 'a'"});
  EXPECT_EQ(errors_of("- name: a\n  set: {rig.x: }\n"),
            std::vector<std::string>{"cases.yaml:2:9: error: set 'rig.x' has no value"});
  EXPECT_EQ(errors_of("- name: a\n  sets: {rig.x: 1}\n"),
            std::vector<std::string>{"cases.yaml:2:3: error: unknown entry 'sets' in a case (name, set)"});
  EXPECT_EQ(errors_of("- name: a\n  set: [rig.x, 1]\n"),
            std::vector<std::string>{"cases.yaml:2:8: error: a case's 'set' is a map of KEY: VALUE"});
  EXPECT_EQ(errors_of("- 3\n"), std::vector<std::string>{"cases.yaml:1:3: error: a case is a map {name: NAME, set: {KEY: VALUE, ...}}"});
  const auto not_yaml = errors_of("- name: [a\n");
  ASSERT_EQ(not_yaml.size(), 1u);
  EXPECT_THAT(not_yaml[0], HasSubstr("cases.yaml:"));
  EXPECT_THAT(not_yaml[0], HasSubstr("error: not YAML"));
  Diagnostics diags;
  load_sweep_cases("/nonexistent/cases.yaml", diags);
  EXPECT_THAT(diags.str(), HasSubstr("/nonexistent/cases.yaml:0:0: error: cannot read the cases file"));
}

TEST(CoreSweep, TheCaseNameLeadsTheSummaries) {
  SweepRun a;
  a.case_name = "eval-01";
  a.values = {"2.68"};
  a.ok = true;
  a.metrics["eval_modal"] = metrics(0.001, 0.002, 10, 0.01);
  SweepRun b = a;
  b.case_name = "eval-02";
  b.ok = false;
  b.error = "exit status 1";
  const std::vector<GridAxis> grid = {{"args.voltage", {"2.68"}}};
  const auto csv = lines(sweep_summary_csv(grid, {a, b}));
  EXPECT_EQ(csv[0], "case,args.voltage,eval,rmse_m,max_abs_m,n,rms_truth_m,status");
  EXPECT_EQ(csv[1], "eval-01,2.68,eval_modal,0.001,0.002,10,0.01,ok");
  EXPECT_EQ(csv[2], "eval-02,2.68,,,,,,failed: exit status 1");
  const auto md = lines(sweep_summary_markdown("t", grid, {a, b}));
  EXPECT_EQ(md[4], "| case | args.voltage | eval_modal RMSE (mm) | eval_modal max (mm) |");
  EXPECT_EQ(md[6], "| eval-01 | 2.68 | 1.000 | 2.000 |");
  EXPECT_EQ(md[7], "| eval-02 | 2.68 | failed | |");
  EXPECT_EQ(md[8], "| **mean RMSE** | | **1.000** | |");
  // Cases without a grid: the case column alone.
  a.values.clear();
  EXPECT_EQ(lines(sweep_summary_csv({}, {a})).at(1), "eval-01,eval_modal,0.001,0.002,10,0.01,ok");
  EXPECT_EQ(lines(sweep_summary_markdown("t", {}, {a})).at(7), "| **mean RMSE** | **1.000** | |");
}

TEST(CoreSweep, DistributionOfSkillAndCoverageOverTheRuns) {
  // Eleven synthetic runs of eval_a with skills 0.1 .. 1.1 (rms truth 0.01), given in a
  // shuffled order, coverages 0.5 .. 1.0; eval_b has no coverage (an estimate), one failed run
  // and one run with nothing scored.
  std::vector<SweepRun> runs;
  const int order[] = {4, 9, 0, 2, 10, 6, 1, 8, 3, 7, 5};
  for (int k : order) {
    SweepRun r;
    r.case_name = "c" + std::to_string(k);
    r.ok = true;
    r.metrics["eval_a"] = metrics(0.001 * (k + 1), 0.01, 100, 0.01);
    r.metrics["eval_a"].coverage_95 = 0.5 + 0.05 * k;
    r.metrics["eval_b"] = metrics(0.002, 0.01, 100, 0.01);
    runs.push_back(r);
  }
  runs[3].metrics["eval_b"] = metrics(0, 0, 0, 0);  // nothing scored: no skill
  SweepRun failed;
  failed.case_name = "broken";
  failed.error = "exit status 1";
  runs.push_back(failed);

  const auto dist = sweep_distribution({}, runs);
  ASSERT_EQ(dist.size(), 2u);
  EXPECT_EQ(dist[0].eval, "eval_a");
  EXPECT_EQ(dist[0].runs, 11u);
  EXPECT_EQ(dist[0].dropped, 1u);
  EXPECT_NEAR(dist[0].skill_median, 0.6, 1e-12);
  EXPECT_NEAR(dist[0].skill_p90, 1.0, 1e-12);  // position 0.9 * 10 = 9 exactly
  EXPECT_NEAR(dist[0].skill_worst, 1.1, 1e-12);
  EXPECT_EQ(dist[0].worst_run, "c10");
  ASSERT_TRUE(dist[0].coverage_median.has_value());
  EXPECT_NEAR(*dist[0].coverage_median, 0.75, 1e-12);
  EXPECT_NEAR(*dist[0].coverage_min, 0.5, 1e-12);
  EXPECT_EQ(dist[1].eval, "eval_b");
  EXPECT_EQ(dist[1].runs, 10u);
  EXPECT_EQ(dist[1].dropped, 2u);
  EXPECT_NEAR(dist[1].skill_median, 0.2, 1e-12);
  EXPECT_FALSE(dist[1].coverage_median.has_value());

  // p90 between order statistics: skills 1, 2, 3, 4 -> position 2.7 -> 3.7.
  std::vector<SweepRun> four;
  for (int k = 1; k <= 4; ++k) {
    SweepRun r;
    r.ok = true;
    r.values = {std::to_string(k)};
    r.metrics["e"] = metrics(k, 0, 1, 1);
    four.push_back(r);
  }
  const auto d4 = sweep_distribution({{"args.k", {}}}, four);
  EXPECT_NEAR(d4.at(0).skill_p90, 3.7, 1e-12);
  EXPECT_NEAR(d4.at(0).skill_median, 2.5, 1e-12);
  EXPECT_EQ(d4.at(0).worst_run, "args.k=4");

  const auto csv = lines(sweep_distribution_csv(dist));
  ASSERT_EQ(csv.size(), 3u);
  EXPECT_EQ(csv[0], "eval,runs,dropped,skill_median,skill_p90,skill_worst,worst_run,coverage_95_median,coverage_95_min");
  EXPECT_EQ(cells(csv[1]).size(), 9u);
  EXPECT_EQ(cells(csv[1])[0], "eval_a");
  EXPECT_EQ(cells(csv[1])[6], "c10");
  EXPECT_NEAR(std::stod(cells(csv[1])[3]), 0.6, 1e-12);
  EXPECT_EQ(cells(csv[2])[7], "");  // no coverage for eval_b

  const std::string md = sweep_summary_markdown("t", {}, runs);
  EXPECT_THAT(md, HasSubstr("## Distribution over the runs"));
  EXPECT_THAT(md, HasSubstr("| eval | runs | median skill | p90 skill | worst skill | worst run | median coverage | lowest coverage |"));
  EXPECT_THAT(md, HasSubstr("| eval_a | 11 (+1 dropped) | 0.600 | 1.000 | 1.100 | c10 | 75.0 % | 50.0 % |"));
  EXPECT_THAT(md, HasSubstr("| eval_b | 10 (+2 dropped) | 0.200 | 0.200 | 0.200 | c4 | - | - |"));
}

TEST(CoreSweep, SkillAndCoverageFromTheRunSummary) {
  const auto m = eval_metrics_from_json(nlohmann::json{{"rmse_m", 0.002}, {"rms_truth_m", 0.01}, {"coverage_95", 0.93}});
  EXPECT_DOUBLE_EQ(m.skill(), 0.2);
  ASSERT_TRUE(m.coverage_95.has_value());
  EXPECT_DOUBLE_EQ(*m.coverage_95, 0.93);
  const auto none = eval_metrics_from_json(nlohmann::json{{"rmse_m", 0.0}, {"rms_truth_m", 0.0}});
  EXPECT_FALSE(none.coverage_95.has_value());
  EXPECT_TRUE(std::isnan(none.skill()));
}
