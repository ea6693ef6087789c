// Target "recording": a recording directory (docs/recording-format.md) read the way
// replay.recording reads it (plugins/replay): read_recording_meta() on meta.yaml, then a
// RecordingTopicReader per topic streaming its CSV rows to the end.
//
// Input: meta.yaml's text, then for each topic in meta.yaml's order (at most 4) the
// content of its CSV file, the parts separated by a line "=====". The files are written
// into a scratch directory (in /dev/shm) holding also img.png, an 8-bit grey frame that
// image rows can name.
//
// Properties beyond "no crash":
//   - a bad meta.yaml, header or row gives std::runtime_error and nothing else, naming the
//     file (and, for rows, a line number inside the file);
//   - an accepted meta.yaml lists distinct topics of real types (not `any`) whose files are
//     distinct paths inside the recording;
//   - every message read has its topic's type, t_avail == t (t_avail >= t for images), and
//     writing it back as a CSV row (what a recording of the replay writes) reads back to
//     the same message, bit for bit; a finished stream stays finished.
#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "fuzz_target.hpp"
#include "scratch_dir.hpp"
#include "tipcast/message_codec.hpp"
#include "tipcast/sdk/image.hpp"
#include "tipcast/recording.hpp"

namespace tipcast_fuzz {

namespace {

namespace fs = std::filesystem;
using namespace tipcast;

bool same_double(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

bool same_payload(const Message& a, const Message& b) {
  if (a.t != b.t || a.t_avail != b.t_avail || a.payload.index() != b.payload.index()) return false;
  switch (a.type()) {
    case MessageType::scalar: return same_double(a.as<Scalar>().value, b.as<Scalar>().value);
    case MessageType::vector3: {
      const auto &x = a.as<Vector3>(), &y = b.as<Vector3>();
      return same_double(x.x, y.x) && same_double(x.y, y.y) && same_double(x.z, y.z);
    }
    case MessageType::count: return a.as<Count>().count == b.as<Count>().count;
    case MessageType::truth: {
      const auto &x = a.as<Truth>(), &y = b.as<Truth>();
      return same_double(x.tip_w, y.tip_w) && same_double(x.tip_w_dot, y.tip_w_dot) &&
             same_double(x.tip_w_ddot, y.tip_w_ddot) && same_double(x.base_d, y.base_d) &&
             same_double(x.base_v, y.base_v) && same_double(x.base_a, y.base_a);
    }
    case MessageType::estimate: {
      const auto &x = a.as<Estimate>(), &y = b.as<Estimate>();
      return same_double(x.value, y.value) && same_double(x.rate, y.rate) && same_double(x.variance, y.variance);
    }
    case MessageType::prediction: {
      const auto &x = a.as<Prediction>(), &y = b.as<Prediction>();
      return x.t_target == y.t_target && same_double(x.value, y.value) && same_double(x.variance, y.variance);
    }
    case MessageType::event: return a.as<Event>().str() == b.as<Event>().str();
    default: return true;
  }
}

/// "DIR/FILE:LINE: ..." with LINE in [1, lines].
bool names_line(const std::string& what, const std::string& path, std::size_t lines) {
  if (what.rfind(path + ":", 0) != 0) return false;
  const std::string rest = what.substr(path.size() + 1);
  std::size_t n = 0, i = 0;
  while (i < rest.size() && rest[i] >= '0' && rest[i] <= '9') n = n * 10 + (rest[i++] - '0');
  return i > 0 && i < rest.size() && rest[i] == ':' && n >= 1 && n <= lines;
}

void write_file(const fs::path& p, std::string_view text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void read_topic(const fs::path& dir, const RecordedTopic& topic) {
  const std::string path = (dir / topic.file).string();
  // The lines of the file as it is on disk: a topic without a part of its own may name a
  // file that is there anyway (img.png).
  std::error_code ec;
  const std::string csv = fs::is_regular_file(path, ec) ? read_file(path) : std::string();
  const std::size_t lines = static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')) + 1;
  std::unique_ptr<RecordingTopicReader> reader;
  try {
    reader = std::make_unique<RecordingTopicReader>(dir.string(), topic);
  } catch (const std::runtime_error& e) {
    FUZZ_CHECK(std::string(e.what()).rfind(path + ":", 0) == 0);
    return;
  }
  try {
    while (auto m = reader->next()) {
      FUZZ_CHECK(m->type() == topic.type);
      if (topic.type == MessageType::image) {
        FUZZ_CHECK(m->t_avail >= m->t);
        const Image& img = m->as<Image>();
        FUZZ_CHECK(!img.mat().empty() && img.mat().type() == CV_8UC1);
        continue;
      }
      FUZZ_CHECK(m->t_avail == m->t);
      std::string row;
      append_csv_row(*m, row);
      const auto owned = split_csv_line(row);
      const std::vector<std::string_view> fields(owned.begin(), owned.end());
      const Message back = parse_csv_row(topic.type, fields);
      FUZZ_CHECK(same_payload(*m, back) || (topic.type == MessageType::event &&
                                            m->as<Event>().str().find_first_of("\r\n") != std::string::npos));
    }
    FUZZ_CHECK(!reader->next());
  } catch (const std::runtime_error& e) {
    FUZZ_CHECK(names_line(e.what(), path, lines));
  }
}

}  // namespace

int recording(const std::uint8_t* data, std::size_t size) {
  const fs::path& base = scratch_dir();
  static const bool frame_written = [&] {
    cv::Mat img(24, 32, CV_8UC1, cv::Scalar(10));
    img(cv::Rect(14, 10, 3, 3)).setTo(250);
    return cv::imwrite((base / "img.png").string(), img);
  }();
  FUZZ_CHECK(frame_written);
  const fs::path dir = base / "rec";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  fs::copy_file(base / "img.png", dir / "img.png");

  std::vector<std::string_view> parts;
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view kSeparator = "\n=====\n";
  for (;;) {
    const auto at = rest.find(kSeparator);
    parts.push_back(rest.substr(0, at));
    if (at == std::string_view::npos) break;
    rest.remove_prefix(at + kSeparator.size());
  }
  write_file(dir / "meta.yaml", parts[0]);

  RecordingMeta meta;
  const std::string meta_path = (dir / "meta.yaml").string();
  try {
    meta = read_recording_meta(dir.string());
  } catch (const std::runtime_error& e) {
    FUZZ_CHECK(std::string(e.what()).rfind(meta_path, 0) == 0);
    return 0;
  }
  FUZZ_CHECK(meta.format == "tipcast-recording/1");
  for (std::size_t i = 0; i < meta.topics.size(); ++i) {
    const RecordedTopic& t = meta.topics[i];
    FUZZ_CHECK(t.type != MessageType::any && !t.file.empty() && !fs::path(t.file).is_absolute());
    for (const auto& part : fs::path(t.file)) FUZZ_CHECK(part != "..");
    for (std::size_t j = 0; j < i; ++j) {
      FUZZ_CHECK(meta.topics[j].topic != t.topic);
      FUZZ_CHECK(fs::path(meta.topics[j].file).lexically_normal() != fs::path(t.file).lexically_normal());
    }
  }
  for (std::size_t i = 0; i < meta.topics.size() && i < 4; ++i) {
    const RecordedTopic& t = meta.topics[i];
    const fs::path file = dir / t.file;
    fs::create_directories(file.parent_path(), ec);
    if (i + 1 < parts.size() && !fs::is_directory(file, ec)) write_file(file, parts[i + 1]);
    read_topic(dir, t);
  }
  return 0;
}

}  // namespace tipcast_fuzz
