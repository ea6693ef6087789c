// tipcast_teach_marker_table: the image teaching of thesis section 3.2.5 on the simulated
// webcam (tipcast::rig::Webcam with its default parameters): the platform is placed still at
// positions `step` apart, the marker's column is found in each frame (CeilingMarkerFinder)
// and the columns are printed as the vision.ceiling_marker parameters table_columns,
// table_start and table_step (YAML).
//
// --static-test repeats the static tests of sections 4.2.1-4.2.2 instead: from the origin,
// 20 positions 1 mm apart, 20 positions 5 mm apart and 30 positions 50 mm apart (seen with
// a different noise seed than the teaching), and prints, as a markdown table, the largest
// and RMS error of the pixel-gain conversion (eq. 3.11) and of the taught table.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "tipcast/rig/webcam.hpp"
#include "tipcast/vision/ceiling_marker.hpp"

namespace {

using tipcast::rig::Webcam;
using tipcast::rig::WebcamParams;
using namespace tipcast::vision;

/// The marker's column with the platform still at x, or nothing when it is not found.
std::optional<double> still_column(Webcam& cam, CeilingMarkerFinder& finder, double x) {
  const std::vector<double> xs(cam.next().blur_times.size(), x);
  const cv::Mat frame = cam.render(xs);
  cam.advance();
  const MarkerFix fix = finder.find(frame);
  if (fix.status != MarkerStatus::found) return std::nullopt;
  return fix.column;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Teach the ceiling-marker table (thesis section 3.2.5) on the simulated webcam"};
  double start = -1.35, step = 0.05;
  int count = 55;
  std::uint64_t seed = 1;
  bool static_test = false;
  app.add_option("--start", start, "first taught platform position, m")->capture_default_str();
  app.add_option("--step", step, "distance between taught positions, m")->capture_default_str();
  app.add_option("--count", count, "number of taught positions")->capture_default_str();
  app.add_option("--seed", seed, "noise seed of the teaching frames")->capture_default_str();
  app.add_flag("--static-test", static_test, "print the static errors of sections 4.2.1-4.2.2 instead");
  CLI11_PARSE(app, argc, argv);
  if (!(step > 0) || count < 2) {
    std::fprintf(stderr, "need --step > 0 and --count >= 2\n");
    return 2;
  }

  const WebcamParams wp;
  CeilingMarkerFinder finder;
  Webcam teacher(wp, seed);
  MarkerPositionModel model;
  model.table_start = start;
  model.table_step = step;
  for (int k = 0; k < count; ++k) {
    const auto c = still_column(teacher, finder, start + k * step);
    if (!c) {
      std::fprintf(stderr, "marker not found at %.3f m: shorten the table\n", start + k * step);
      return 1;
    }
    model.table_columns.push_back(*c);
  }
  if (!static_test) {
    std::printf("table_start: %.4f\ntable_step: %.4f\ntable_columns: [", start, step);
    for (std::size_t k = 0; k < model.table_columns.size(); ++k) std::printf("%s%.3f", k ? ", " : "", model.table_columns[k]);
    std::printf("]\n");
    return 0;
  }
  tipcast::require_valid_fields(model);
  Webcam tester(wp, seed + 1000);
  std::printf("| sampling | samples | found | max error, pixel gain (mm) | RMS, pixel gain (mm) | max error, taught table (mm) | RMS, taught table (mm) |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
  const struct {
    const char* name;
    double spacing;
    int samples;
  } tests[] = {{"1 mm", 0.001, 20}, {"5 mm", 0.005, 20}, {"50 mm", 0.05, 30}};
  for (const auto& test : tests) {
    double max_gain = 0, max_table = 0, ss_gain = 0, ss_table = 0;
    int found = 0;
    for (int i = 0; i < test.samples; ++i) {
      const double x = i * test.spacing;
      const auto c = still_column(tester, finder, x);
      if (!c) continue;
      ++found;
      const double eg = model.position_from_gain(*c) - x, et = model.position(*c) - x;
      max_gain = std::max(max_gain, std::abs(eg));
      max_table = std::max(max_table, std::abs(et));
      ss_gain += eg * eg;
      ss_table += et * et;
    }
    const double n = std::max(found, 1);
    std::printf("| %s | %d | %d | %.1f | %.1f | %.1f | %.1f |\n", test.name, test.samples, found, max_gain * 1e3,
                std::sqrt(ss_gain / n) * 1e3, max_table * 1e3, std::sqrt(ss_table / n) * 1e3);
  }
  return 0;
}
