// Target "frame": the bytes of a recorded camera frame (DIR/<topic>/NNNNNN.png,
// docs/recording-format.md#image-frames) through the path a replayed camera topic takes:
// RecordingTopicReader decodes
// the file named by an image row with OpenCV, and vision.led_tracker's LedTracker measures
// the tip LED in it (plugins/vision). The frame is tracked twice, 10 ms apart, so the second
// search uses the predicted window of the first fix.
//
// Input: the frame file's bytes (PNG, or anything else a corrupted recording could hold).
//
// Properties beyond "no crash":
//   - the reader gives an 8-bit single-channel PNG image within kMaxFramePixels and
//     kMaxFrameBytes, or std::runtime_error naming the row;
//   - a fix lies inside the frame, with an area in [min_area, max_area], a threshold of at
//     least min_contrast and a finite, non-negative streak length; the tracker's counters
//     add up (frames = found + misses + bad images).
#include <cmath>
#include <fstream>
#include <string>

#include "fuzz_target.hpp"
#include "scratch_dir.hpp"
#include "tipcast/recording.hpp"
#include "tipcast/sdk/image.hpp"
#include "tipcast/vision/led_tracker.hpp"

namespace tipcast_fuzz {

namespace {

namespace fs = std::filesystem;
using namespace tipcast;

void check_fix(const vision::LedFix& fix, const cv::Mat& img, const vision::LedTrackerParams& p) {
  if (fix.status != vision::LedStatus::found) return;
  FUZZ_CHECK(std::isfinite(fix.column) && std::isfinite(fix.row));
  FUZZ_CHECK(fix.column >= 0 && fix.column <= img.cols - 1 && fix.row >= 0 && fix.row <= img.rows - 1);
  FUZZ_CHECK(fix.area >= p.min_area && fix.area <= p.max_area);
  FUZZ_CHECK(fix.threshold >= p.min_contrast);
  FUZZ_CHECK(std::isfinite(fix.streak_length) && fix.streak_length >= 0);
  FUZZ_CHECK(fix.heading >= -1 && fix.heading <= 1);
  FUZZ_CHECK(!fix.column_rate || std::isfinite(*fix.column_rate));
}

}  // namespace

int frame(const std::uint8_t* data, std::size_t size) {
  const fs::path dir = scratch_dir() / "frame";
  static const bool made = [&] {
    fs::create_directories(dir / "cam");
    std::ofstream csv(dir / "cam.csv", std::ios::binary);
    csv << "t,t_avail,file\n0.008000000,0.103795554,cam/000000.png\n";
    return static_cast<bool>(csv);
  }();
  FUZZ_CHECK(made);
  {
    std::ofstream png(dir / "cam" / "000000.png", std::ios::binary | std::ios::trunc);
    png.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  const RecordedTopic topic{"cam/image", MessageType::image, "cam.csv"};
  RecordingTopicReader reader(dir.string(), topic);
  std::optional<Message> m;
  try {
    m = reader.next();
  } catch (const std::runtime_error& e) {
    FUZZ_CHECK(std::string(e.what()).rfind((dir / "cam.csv").string() + ":2: frame file", 0) == 0);
    return 0;
  }
  FUZZ_CHECK(m && m->type() == MessageType::image);
  const cv::Mat& img = m->as<Image>().mat();
  FUZZ_CHECK(!img.empty() && img.type() == CV_8UC1 && img.dims == 2);
  FUZZ_CHECK(static_cast<std::uint64_t>(img.total()) <= kMaxFramePixels && size <= kMaxFrameBytes);

  const vision::LedTrackerParams params;
  vision::LedTracker tracker(params);
  for (const double t : {0.008, 0.018}) check_fix(tracker.track(img, t), img, params);
  const auto& s = tracker.stats();
  FUZZ_CHECK(s.frames == 2 && s.frames == s.found + s.misses + s.bad_images && s.bad_images == 0);
  return 0;
}

}  // namespace tipcast_fuzz
