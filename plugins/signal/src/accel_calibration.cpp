#include "tipcast/signal/accel_calibration.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>

#include "tipcast/sdk/text.hpp"

namespace tipcast::signal {

namespace {

std::optional<CaptureFace> parse_face(const std::string& s) {
  if (s.size() < 3 || s[1] != '_' || (s[0] != 'x' && s[0] != 'y' && s[0] != 'z')) return std::nullopt;
  const std::string dir = s.substr(2);
  if (dir != "towards" && dir != "against") return std::nullopt;
  return CaptureFace{s[0] - 'x', dir == "towards"};
}

std::optional<double> parse_number(const std::string& s) {
  double v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

std::string face_name(const CaptureFace& face) {
  return std::string(1, static_cast<char>('x' + face.axis)).append(face.towards ? "_towards" : "_against");
}

std::vector<CaptureSample> read_calibration_csv(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw CalibrationDataError(file + ": cannot open");
  std::string line;
  int line_no = 0;
  std::map<std::string, std::size_t> col;
  std::vector<CaptureSample> out;
  auto where = [&] { return std::string(file).append(":").append(std::to_string(line_no)).append(": "); };
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::vector<std::string> cells;  // commas only: a capture file has no quoted cells
    for (std::string_view c : split(t, ',')) cells.emplace_back(trim(c));
    if (col.empty()) {
      for (std::size_t i = 0; i < cells.size(); ++i) col[cells[i]] = i;
      for (const char* need : {"face", "x", "y", "z"}) {
        if (!col.count(need)) throw CalibrationDataError(where().append("header has no '").append(need).append("' column"));
      }
      continue;
    }
    auto cell = [&](const char* name) -> const std::string& {
      const std::size_t i = col.at(name);
      if (i >= cells.size()) throw CalibrationDataError(where().append("missing '").append(name).append("' cell"));
      return cells[i];
    };
    CaptureSample s;
    const auto face = parse_face(cell("face"));
    if (!face)
      throw CalibrationDataError(where().append("face '").append(cell("face")).append(
          "' is none of x_towards, x_against, y_towards, y_against, z_towards, z_against"));
    s.face = *face;
    const char* names[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      const auto v = parse_number(cell(names[i]));
      if (!v) throw CalibrationDataError(where().append("'").append(names[i]).append("' is not a finite number: '").append(cell(names[i])).append("'"));
      s.volts[i] = *v;
    }
    out.push_back(s);
  }
  if (col.empty()) throw CalibrationDataError(file + ": no header row");
  return out;
}

AccelIdentification identify_accel(const std::vector<CaptureSample>& samples, double gravity) {
  // Means of each capture (face), per output axis.
  std::array<std::array<double, 3>, 6> sum{};
  std::array<std::size_t, 6> count{};
  auto index = [](const CaptureFace& f) { return 2 * f.axis + (f.towards ? 0 : 1); };
  for (const auto& s : samples) {
    const int k = index(s.face);
    for (int i = 0; i < 3; ++i) sum[k][i] += s.volts[i];
    ++count[k];
  }
  AccelIdentification r;
  r.calibration.gravity = gravity;
  for (int axis = 0; axis < 3; ++axis) {
    AxisIdentification& a = r.axes[axis];
    const std::size_t nt = count[2 * axis], na = count[2 * axis + 1];
    a.samples_towards = nt;
    a.samples_against = na;
    if (nt == 0 || na == 0) {
      a.error = std::string("no ")
                    .append(face_name({axis, nt == 0}))
                    .append(" capture");
      if (nt == 0 && na == 0) a.error = std::string("no ").append(1, static_cast<char>('x' + axis)).append("_towards or _against capture");
      continue;
    }
    a.max_v = sum[2 * axis][axis] / static_cast<double>(nt);
    a.min_v = sum[2 * axis + 1][axis] / static_cast<double>(na);
    a.offset = 0.5 * (a.max_v + a.min_v);
    a.gain = a.max_v - a.offset;
    if (!(a.gain > 0)) {
      a.error = "the output facing towards gravity is not above the output facing against it (axis reversed?)";
      continue;
    }
    a.ok = true;
    r.calibration.offset[axis] = a.offset;
    r.calibration.gain[axis] = a.gain;
  }
  for (int axis = 2; axis >= 0; --axis) {
    for (bool towards : {true, false}) {
      const CaptureFace f{axis, towards};
      const int k = index(f);
      if (!count[k]) continue;
      CaptureCheck c;
      c.face = f;
      c.samples = count[k];
      for (int i = 0; i < 3; ++i) c.accel[i] = r.calibration.to_accel(i, sum[k][i] / static_cast<double>(count[k]));
      r.checks.push_back(c);
    }
  }
  return r;
}

}  // namespace tipcast::signal
