// Recording directories (docs/recording-format.md#recording-directory): writer and reader.
//
//   DIR/meta.yaml          format, pipeline, seed, topics
//   DIR/<topic>.csv        one per topic, '/' replaced by '.', header row first
//   DIR/<topic>/NNNNNN.png frames of an image topic (8-bit grayscale)
//
// The writer streams rows as they are published and ends every row with '\n', so a row
// without one is a half-written row: the reader ignores it with a warning. meta.yaml is
// written once, atomically (a temporary file renamed), before the first row, so a run
// killed at any point leaves a readable directory.
//
// Durability. Rows are buffered per topic and reach the file (write(2), whole rows only)
// when a topic's buffer holds 64 KiB, and, for every topic, at least every
// RecordingOptions::flush_interval of wall-clock time (0.25 s by default), from a flusher
// thread, so a slow topic (30 fps frames, events, a 1 Hz status) is never held back by a
// fast one and rows also reach the file while the run waits (the realtime clock). What a
// SIGKILL or the OOM killer loses is then the rows of the last flush_interval of wall time
// and at most one half-written row per file, whatever the clock: on the fast clock that
// is more simulated time, the same wall time. write(2) puts the rows in the kernel's page
// cache, which survives the death of the process; there is no fsync, so a power cut or
// kernel crash may lose what the file system had not written yet. A frame's PNG is
// written and closed before its row is buffered, so a row on disk never names a frame
// that is not whole (a kill may leave the last frames written but unlisted; the reader
// never sees them). A failed write (full disk) stops that file, which keeps the rows
// before it, and is reported by the next write(), flush() or close().
//
// Output directory. A recording goes into a directory that does not exist yet (it is
// created with its parents) or is empty. A non-empty directory is refused, unless
// RecordingOptions::overwrite is set and the directory is a tipcast recording (its
// meta.yaml says `format: tipcast-recording/...`): then everything in it is removed first.
// A non-empty directory that is not a recording is never emptied, so a mistyped
// `--record ~ --overwrite` deletes nothing. prepare_recording_dir() does this check (and
// the creating or emptying) on its own, so that a command can refuse a bad output before
// it runs anything; the writer's constructor does it again (a no-op on the empty
// directory prepare_recording_dir() leaves).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tipcast/sdk/message.hpp"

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

struct RecordingOptions {
  /// Empty an existing recording in the output directory first (see the top of this file).
  bool overwrite = false;
  /// The longest wall time a row waits in its buffer before it reaches the file.
  std::chrono::milliseconds flush_interval{250};
};

/// Makes DIR ready for a new recording: creates it (with its parents) if it does not exist,
/// accepts it if it is an empty directory, and with `overwrite` empties it if it holds a
/// tipcast recording. Throws std::runtime_error with a message that starts with DIR and
/// says why, with the system's reason where there is one:
///   "DIR: cannot create recording directory: Permission denied"
///   "DIR: exists and is not a directory"
///   "DIR: already holds a recording (meta.yaml); refusing to overwrite it without --overwrite"
///   "DIR: is not empty and is not a tipcast recording (no meta.yaml); refusing to write into it"
///   "DIR: is not empty and is not a tipcast recording (no meta.yaml); refusing to empty it"
///   "DIR: cannot empty: DIR/ENTRY: REASON"
/// Call it after the configuration is known to be good and before the run starts: with
/// `overwrite` it deletes the old recording.
void prepare_recording_dir(const std::string& dir, bool overwrite);

class RecordingWriter {
 public:
  /// prepare_recording_dir(dir, options.overwrite), then writes the headers and meta.yaml;
  /// throws std::runtime_error (the messages above, or a file that cannot be written).
  RecordingWriter(std::string dir, RecordingMeta meta, RecordingOptions options = {});
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;
  /// Index of a topic in meta.topics, or -1.
  int topic_index(const std::string& topic) const;
  /// Buffers one row (an image topic's frame is written to its PNG first). Called from one
  /// thread at a time; throws on a failed write, this one's or the flusher's since the last
  /// report.
  void write(int topic_index, const Message& msg);
  /// Flushes every file (safe to call often).
  void flush();
  /// Stops the flusher, flushes and closes; further writes are ignored.
  void close();
  const std::string& dir() const { return dir_; }
  std::uint64_t rows_written() const { return rows_; }
  /// write(2) calls made so far on the topic's file, header included (for tests: a slow
  /// topic's rows reach the file in time, a fast topic's in blocks).
  std::uint64_t file_writes(int topic_index) const;

 private:
  struct TopicFile;
  void flush_locked();
  void flusher_loop();
  std::string dir_;
  RecordingMeta meta_;
  RecordingOptions options_;
  std::vector<std::unique_ptr<TopicFile>> files_;
  std::string row_;  // the row being formatted, outside the lock
  std::uint64_t rows_ = 0;
  bool closed_ = false;
  // The flusher thread shares the buffers and files with write(): mutex_ guards them.
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::string flusher_error_;  // a failed write in the flusher, reported by the next call
  std::thread flusher_;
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
