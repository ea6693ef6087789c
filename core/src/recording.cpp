#include "tipcast/recording.hpp"
#include "tipcast/sdk/image.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <algorithm>
#include <csignal>
#include <exception>
#include <filesystem>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "png_frames.hpp"
#include "tipcast/message_codec.hpp"

namespace tipcast {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kFlushBytes = 64 * 1024;

/// A file written with plain write(2): only whole rows ever reach it, so a process
/// killed at any moment (SIGKILL, the OOM killer) leaves the rows of its last flush and
/// nothing after them; a failed write (a full disk, RLIMIT_FSIZE) may leave part of one
/// row, which the reader recognises by its missing newline. After a failed write the file
/// is never written again (a later row after a cut one would corrupt the middle of the
/// file), so what is on disk stays a valid, shorter recording.
class RowFile {
 public:
  explicit RowFile(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
  }
  ~RowFile() {
    try {
      flush();
    } catch (const std::exception&) {
      // Destructors must not throw; close() is where a failure is reported.
    }
    if (fd_ >= 0) ::close(fd_);
  }
  RowFile(const RowFile&) = delete;
  RowFile& operator=(const RowFile&) = delete;
  std::string& buffer() { return buf_; }
  bool failed() const { return failed_; }
  std::uint64_t writes() const { return writes_; }
  void maybe_flush() {
    if (buf_.size() >= kFlushBytes) flush();
  }
  void flush() {
    if (failed_) {
      buf_.clear();
      return;
    }
    std::size_t done = 0;
    while (done < buf_.size()) {
      const ssize_t n = ::write(fd_, buf_.data() + done, buf_.size() - done);
      ++writes_;
      if (n < 0) {
        if (errno == EINTR) continue;
        const int err = errno;
        failed_ = true;
        buf_.clear();
        throw std::runtime_error(path_ + ": write failed (" + std::strerror(err) +
                                 "); the recording keeps the rows written before");
      }
      done += static_cast<std::size_t>(n);
    }
    buf_.clear();
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool failed_ = false;
  std::uint64_t writes_ = 0;
  std::string buf_;
};

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    RowFile f(tmp);
    f.buffer() = text;
    f.flush();  // throws on a full disk: no meta.yaml rather than a cut one
  }
  fs::rename(tmp, path);
}

std::string meta_text(const RecordingMeta& meta) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "format" << YAML::Value << meta.format;
  e << YAML::Key << "pipeline" << YAML::Value << meta.pipeline;
  e << YAML::Key << "seed" << YAML::Value << meta.seed;
  e << YAML::Key << "topics" << YAML::Value << YAML::BeginSeq;
  for (const auto& t : meta.topics) {
    e << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "topic" << YAML::Value << t.topic;
    e << YAML::Key << "type" << YAML::Value << std::string(message_type_name(t.type));
    e << YAML::Key << "file" << YAML::Value << t.file;
    e << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

bool is_safe_relative(const std::string& p) {
  const fs::path path(p);
  if (p.empty() || path.is_absolute()) return false;
  for (const auto& part : path) {
    if (part == "..") return false;
  }
  return true;
}

// A recorded frame (kMaxFrameBytes, kMaxFramePixels): the PNG signature and the IHDR chunk's
// width and height (PNG spec 11.2.2: the first chunk, big-endian) are checked before OpenCV
// decodes anything.
cv::Mat read_frame_file(const std::string& path, const std::string& rel) {
  std::error_code ec;
  std::ifstream in(path, std::ios::binary);
  if (!fs::is_regular_file(path, ec) || !in) throw std::invalid_argument("frame file '" + rel + "' is missing");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(std::max<std::streamoff>(in.tellg(), 0));
  if (size > kMaxFrameBytes) {
    throw std::invalid_argument("frame file '" + rel + "' has " + std::to_string(size) + " bytes (at most " +
                                std::to_string(kMaxFrameBytes) + ")");
  }
  std::vector<unsigned char> bytes(size);
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  static constexpr unsigned char kIhdr[8] = {0, 0, 0, 13, 'I', 'H', 'D', 'R'};
  if (!in || size < 24 || !std::equal(kSignature, kSignature + 8, bytes.begin()) ||
      !std::equal(kIhdr, kIhdr + 8, bytes.begin() + 8)) {
    throw std::invalid_argument("frame file '" + rel + "' is not a PNG file");
  }
  const auto be32 = [&](std::size_t at) {
    return std::uint32_t{bytes[at]} << 24 | std::uint32_t{bytes[at + 1]} << 16 | std::uint32_t{bytes[at + 2]} << 8 |
           std::uint32_t{bytes[at + 3]};
  };
  const std::uint64_t width = be32(16), height = be32(20);
  if (width * height > kMaxFramePixels) {
    throw std::invalid_argument("frame file '" + rel + "' declares " + std::to_string(width) + " x " +
                                std::to_string(height) + " pixels (at most " + std::to_string(kMaxFramePixels) + ")");
  }
  return png_frames::read_gray(bytes, rel);
}

std::string frame_dir_of(const std::string& csv_file) {
  return csv_file.size() > 4 && csv_file.ends_with(".csv") ? csv_file.substr(0, csv_file.size() - 4) : csv_file + ".d";
}

}  // namespace

std::string topic_file_name(const std::string& topic) {
  std::string out = topic;
  for (char& c : out) {
    if (c == '/') c = '.';
  }
  return out + ".csv";
}

struct RecordingWriter::TopicFile {
  RecordedTopic topic;
  RowFile file;
  std::string frame_dir;  // relative, for image topics
  std::uint64_t frames = 0;
  TopicFile(RecordedTopic t, const std::string& path) : topic(std::move(t)), file(path) {}
};

namespace {

/// True when `dir` holds a meta.yaml whose format is a tipcast recording's.
bool holds_tipcast_recording(const fs::path& dir) {
  try {
    const YAML::Node root = YAML::LoadFile((dir / "meta.yaml").string());
    return root.IsMap() && root["format"] && root["format"].IsScalar() &&
           root["format"].Scalar().starts_with("tipcast-recording/");
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

void prepare_recording_dir(const std::string& dir, bool overwrite) {
  const fs::path path(dir);
  if (dir.empty()) throw std::runtime_error("recording directory: empty path");
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) {  // missing, or its path cannot be followed: creating it says why
    fs::create_directories(path, ec);
    if (ec) throw std::runtime_error(dir + ": cannot create recording directory: " + ec.message());
    return;
  }
  if (!fs::is_directory(status)) throw std::runtime_error(dir + ": exists and is not a directory");
  std::vector<fs::path> entries;
  for (fs::directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec)) entries.push_back(it->path());
  if (ec) throw std::runtime_error(dir + ": cannot read recording directory: " + ec.message());
  if (entries.empty()) return;
  if (!holds_tipcast_recording(path)) {
    throw std::runtime_error(dir + ": is not empty and is not a tipcast recording (no meta.yaml); refusing to " +
                             (overwrite ? "empty it" : "write into it"));
  }
  if (!overwrite) {
    throw std::runtime_error(dir + ": already holds a recording (meta.yaml); refusing to overwrite it without --overwrite");
  }
  // meta.yaml goes last: a directory emptied halfway (a kill, a file that cannot be
  // removed) still says it is a recording, so that overwriting it again is allowed.
  std::stable_partition(entries.begin(), entries.end(), [](const fs::path& p) { return p.filename() != "meta.yaml"; });
  for (const auto& entry : entries) {
    fs::remove_all(entry, ec);  // a symbolic link is removed, not what it points to
    if (ec) throw std::runtime_error(dir + ": cannot empty: " + entry.string() + ": " + ec.message());
  }
}

RecordingWriter::RecordingWriter(std::string dir, RecordingMeta meta, RecordingOptions options)
    : dir_(std::move(dir)), meta_(std::move(meta)), options_(options) {
  prepare_recording_dir(dir_, options_.overwrite);
  std::error_code ec;
  for (auto& t : meta_.topics) {
    if (t.file.empty()) t.file = topic_file_name(t.topic);
    auto tf = std::make_unique<TopicFile>(t, (fs::path(dir_) / t.file).string());
    std::string& header = tf->file.buffer();
    for (const auto& col : csv_columns(t.type)) header.append(header.empty() ? "" : ",").append(col);
    header += '\n';
    if (t.type == MessageType::image) {
      tf->frame_dir = frame_dir_of(t.file);
      fs::create_directories(fs::path(dir_) / tf->frame_dir, ec);
      if (ec) throw std::runtime_error(dir_ + "/" + tf->frame_dir + ": cannot create frame directory: " + ec.message());
    }
    tf->file.flush();
    files_.push_back(std::move(tf));
  }
  write_file_atomically((fs::path(dir_) / "meta.yaml").string(), meta_text(meta_));
  if (options_.flush_interval.count() > 0) flusher_ = std::thread([this] { flusher_loop(); });
}

RecordingWriter::~RecordingWriter() {
  try {
    close();
  } catch (...) {
    // Destructors must not throw; close() was the place to report a failure.
  }
}

int RecordingWriter::topic_index(const std::string& topic) const {
  for (std::size_t i = 0; i < meta_.topics.size(); ++i) {
    if (meta_.topics[i].topic == topic) return static_cast<int>(i);
  }
  return -1;
}

std::uint64_t RecordingWriter::file_writes(int topic_index) const {
  std::lock_guard lock(mutex_);
  if (topic_index < 0 || topic_index >= static_cast<int>(files_.size())) return 0;
  return files_[topic_index]->file.writes();
}

void RecordingWriter::write(int topic_index, const Message& msg) {
  if (closed_ || topic_index < 0 || topic_index >= static_cast<int>(files_.size())) return;
  TopicFile& tf = *files_[topic_index];
  {
    std::lock_guard lock(mutex_);
    if (!flusher_error_.empty()) {
      const std::string error = std::move(flusher_error_);
      flusher_error_.clear();
      throw std::runtime_error(error);
    }
    if (tf.file.failed()) return;
  }
  // The row is formatted, and a frame encoded and written, outside the lock: the flusher
  // never waits for a PNG. The frame's file is whole and closed before its row exists.
  row_.clear();
  ImageWriter image_writer;
  if (tf.topic.type == MessageType::image) {
    image_writer = [&](const Image& img) {
      char name[32];
      std::snprintf(name, sizeof name, "%06llu.png", static_cast<unsigned long long>(tf.frames++));
      const std::string rel = tf.frame_dir + "/" + name;
      if (const auto why = png_frames::write_gray((fs::path(dir_) / rel).string(), img.mat()); !why.empty()) {
        throw std::runtime_error(dir_ + "/" + rel + ": cannot write frame: " + why);
      }
      return rel;
    };
  }
  append_csv_row(msg, row_, image_writer);  // throws before anything is buffered
  row_ += '\n';
  std::lock_guard lock(mutex_);
  tf.file.buffer() += row_;
  ++rows_;
  tf.file.maybe_flush();
}

void RecordingWriter::flush_locked() {
  // Every file is flushed even when one fails; the first failure is reported.
  std::exception_ptr first;
  for (auto& f : files_) {
    try {
      f->file.flush();
    } catch (...) {
      if (!first) first = std::current_exception();
    }
  }
  if (first) std::rethrow_exception(first);
}

void RecordingWriter::flusher_loop() {
  // Signals are for the threads that wait for them, never for this one.
  sigset_t all;
  sigfillset(&all);
  pthread_sigmask(SIG_BLOCK, &all, nullptr);
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    wake_.wait_for(lock, options_.flush_interval, [this] { return stopping_; });
    if (stopping_) break;
    try {
      flush_locked();
    } catch (const std::exception& e) {
      if (flusher_error_.empty()) flusher_error_ = e.what();
    }
  }
}

void RecordingWriter::flush() {
  std::lock_guard lock(mutex_);
  if (!flusher_error_.empty()) {
    const std::string error = std::move(flusher_error_);
    flusher_error_.clear();
    throw std::runtime_error(error);
  }
  flush_locked();
}

void RecordingWriter::close() {
  if (closed_) return;
  closed_ = true;
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (flusher_.joinable()) flusher_.join();
  try {
    flush();
  } catch (...) {
    files_.clear();
    throw;
  }
  files_.clear();
}

RecordingMeta read_recording_meta(const std::string& dir) {
  const std::string path = (fs::path(dir) / "meta.yaml").string();
  if (!fs::is_regular_file(path)) throw std::runtime_error(path + ": no recording here (meta.yaml not found)");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  RecordingMeta meta;
  const auto where = [&](const YAML::Node& n) {
    return path + ":" + std::to_string(n.Mark().is_null() ? 0 : n.Mark().line + 1);
  };
  if (!root.IsMap() || !root["format"] || !root["format"].IsScalar()) throw std::runtime_error(path + ": no 'format'");
  meta.format = root["format"].Scalar();
  if (meta.format != "tipcast-recording/1") {
    throw std::runtime_error(where(root["format"]) + ": unsupported format '" + meta.format +
                             "' (this tipcast reads tipcast-recording/1)");
  }
  if (root["pipeline"] && root["pipeline"].IsScalar()) meta.pipeline = root["pipeline"].Scalar();
  if (root["seed"]) {
    try {
      meta.seed = root["seed"].as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(where(root["seed"]) + ": seed is not a non-negative integer");
    }
  }
  const YAML::Node topics = root["topics"];
  if (!topics || !topics.IsSequence()) throw std::runtime_error(path + ": 'topics' must be a list");
  for (const auto& t : topics) {
    if (!t.IsMap() || !t["topic"] || !t["type"] || !t["topic"].IsScalar() || !t["type"].IsScalar()) {
      throw std::runtime_error(where(t) + ": each topic needs 'topic' and 'type'");
    }
    RecordedTopic rt;
    rt.topic = t["topic"].Scalar();
    const auto type = message_type_from_name(t["type"].Scalar());
    if (!type || *type == MessageType::any) {
      throw std::runtime_error(where(t["type"]) + ": unknown type '" + t["type"].Scalar() + "'");
    }
    rt.type = *type;
    rt.file = t["file"] && t["file"].IsScalar() ? t["file"].Scalar() : topic_file_name(rt.topic);
    if (!is_safe_relative(rt.file)) {
      throw std::runtime_error(where(t) + ": file '" + rt.file + "' must be a path inside the recording");
    }
    for (const auto& other : meta.topics) {
      if (other.topic == rt.topic) throw std::runtime_error(where(t) + ": topic '" + rt.topic + "' is listed twice");
      // One file per topic: two readers of one file would each read the other's rows as its own.
      if (fs::path(other.file).lexically_normal() == fs::path(rt.file).lexically_normal()) {
        throw std::runtime_error(where(t) + ": file '" + rt.file + "' of topic '" + rt.topic +
                                 "' is already the file of topic '" + other.topic + "'");
      }
    }
    meta.topics.push_back(std::move(rt));
  }
  return meta;
}

RecordingTopicReader::RecordingTopicReader(const std::string& dir, const RecordedTopic& topic)
    : dir_(dir), path_((fs::path(dir) / topic.file).string()), topic_(topic), in_(path_, std::ios::binary) {
  if (!in_) throw std::runtime_error(path_ + ": cannot open");
  std::string header;
  if (!std::getline(in_, header)) throw std::runtime_error(path_ + ":1: empty file (no header row)");
  line_ = 1;
  std::vector<std::string> fields;
  try {
    fields = split_csv_line(header);
  } catch (const std::invalid_argument&) {
    // An unterminated quote: not a header of ours, reported below as any wrong header is
    // (the exception alone would name neither the file nor the line).
  }
  const auto cols = csv_columns(topic.type);
  bool ok = fields.size() >= cols.size();
  for (std::size_t i = 0; ok && i < cols.size(); ++i) ok = fields[i] == cols[i];
  if (!ok) {
    std::string want;
    for (const auto& c : cols) want.append(want.empty() ? "" : ",").append(c);
    throw std::runtime_error(path_ + ":1: header must start with " + want);
  }
}

std::optional<Message> RecordingTopicReader::next() {
  std::string line;
  while (std::getline(in_, line)) {
    ++line_;
    const bool complete = !in_.eof();  // getline stopped at '\n', not at the end of the file
    if (!complete) {
      if (!line.empty()) {
        warning_ = path_ + ":" + std::to_string(line_) + ": half-written last row ignored";
      }
      return std::nullopt;
    }
    if (line.empty() || line == "\r") continue;
    try {
      const auto owned = split_csv_line(line);
      std::vector<std::string_view> fields(owned.begin(), owned.end());
      ImageReader reader = [&](std::string_view file) {
        const std::string rel(file);
        if (!is_safe_relative(rel)) throw std::invalid_argument("frame file '" + rel + "' is outside the recording");
        return make_image(read_frame_file((fs::path(dir_) / rel).string(), rel));
      };
      return parse_csv_row(topic_.type, fields, reader);
    } catch (const std::exception& e) {
      throw std::runtime_error(path_ + ":" + std::to_string(line_) + ": " + e.what());
    }
  }
  return std::nullopt;
}

}  // namespace tipcast
