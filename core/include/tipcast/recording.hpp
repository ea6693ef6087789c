// Recording directories (contract section 5): writer and reader.
//
//   DIR/meta.yaml          format, pipeline, seed, topics
//   DIR/<topic>.csv        one per topic, '/' replaced by '.', header row first
//   DIR/<topic>/NNNNNN.png frames of an image topic (8-bit grayscale)
//
// The writer streams rows as they are published and ends every row with '\n', so a row
// without one is a half-written row: the reader ignores it with a warning. meta.yaml is
// written once, atomically (a temporary file renamed), before the first row, so a run
// killed at any point leaves a readable directory. Rows are written in blocks of whole
// rows (64 KiB per topic); a failed write (full disk) stops that file, which keeps the
// rows before it, and is reported by write(), flush() or close().
#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tipcast/message.hpp"

namespace tipcast {

struct RecordedTopic {
  std::string topic;
  MessageType type = MessageType::scalar;
  std::string file;  ///< relative to the directory
};

struct RecordingMeta {
  std::string format = "tipcast-recording/1";
  std::string pipeline;
  std::uint64_t seed = 0;
  std::vector<RecordedTopic> topics;
};

/// "rig/accel" -> "rig.accel.csv"
std::string topic_file_name(const std::string& topic);

class RecordingWriter {
 public:
  /// Creates DIR (and parents); throws std::runtime_error if it cannot.
  RecordingWriter(std::string dir, RecordingMeta meta);
  ~RecordingWriter();
  /// Index of a topic in meta.topics, or -1.
  int topic_index(const std::string& topic) const;
  void write(int topic_index, const Message& msg);
  /// Flushes every file (safe to call often).
  void flush();
  /// Flushes and closes; further writes are ignored.
  void close();
  const std::string& dir() const { return dir_; }
  std::uint64_t rows_written() const { return rows_; }

 private:
  struct TopicFile;
  std::string dir_;
  RecordingMeta meta_;
  std::vector<std::unique_ptr<TopicFile>> files_;
  std::uint64_t rows_ = 0;
  bool closed_ = false;
};

/// Reads meta.yaml; throws std::runtime_error naming the file and the problem.
RecordingMeta read_recording_meta(const std::string& dir);

/// Limits on a recorded frame file: a PNG (by its signature) of at most kMaxFrameBytes whose
/// header declares at most kMaxFramePixels, checked before anything is decoded (a recording is
/// untrusted input: a small PNG can declare an image of gigabytes). The rig's frames are
/// 430 x 64 and a webcam's 640 x 480; 4096 x 4096 leaves room for any real camera.
inline constexpr std::size_t kMaxFrameBytes = 64u << 20;
inline constexpr std::uint64_t kMaxFramePixels = 4096u * 4096u;

/// Streams one topic's rows in file order.
class RecordingTopicReader {
 public:
  RecordingTopicReader(const std::string& dir, const RecordedTopic& topic);
  /// The next message, or nothing at the end. A malformed row throws std::runtime_error
  /// with `FILE:LINE: ...`; a half-written last row ends the stream with a warning.
  std::optional<Message> next();
  const RecordedTopic& topic() const { return topic_; }
  /// The warning about a half-written last row, if there was one.
  const std::string& truncation_warning() const { return warning_; }

 private:
  std::string dir_;
  std::string path_;
  RecordedTopic topic_;
  std::ifstream in_;
  std::size_t line_ = 0;
  std::string warning_;
};

}  // namespace tipcast
