// replay.recording: re-publishes a recording (docs/recording-format.md#replaying-a-recording) under its original
// topic names, each message at its t_avail (images) or t (everything else), so that a
// processing graph runs on a recording exactly as on the source that made it.
//
//   (source) --> [replay.recording] --> one output per recorded topic, e.g. rig/accel
//
// Topics are merged in delivery order; at equal times, in the order of meta.yaml. A row
// that would be delivered before the one before it is dropped, counted and reported as an
// event. A malformed row stops the run with FILE:LINE; a half-written last row (a cut
// recording) ends its topic with a warning. The runtime's own topics (runtime/...) are
// not re-published: the replaying runtime has its own.
#include <filesystem>
#include <memory>

#include <spdlog/spdlog.h>

#include "tipcast/sdk/plugin.hpp"
#include "tipcast/recording.hpp"

namespace tipcast::replay {

namespace {

namespace fs = std::filesystem;

struct ReplayParams {
  std::string dir;
  std::vector<std::string> topics;
  double speed = 1.0;

  static void describe(FieldList<ReplayParams>& f) {
    f.field(&ReplayParams::dir, "dir", "recording directory (relative: to the pipeline file; given by --set: to the current directory)")
        .required()
        .path();
    f.field(&ReplayParams::topics, "topics", "topics to replay (empty: all)");
    f.field(&ReplayParams::speed, "speed", "realtime pacing: simulated seconds per wall second").range(1e-3, 1e3);
  }
};

class RecordingReplay final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    spec.params(params_, "replay");
  }

  void configure(ConfigureContext& ctx) override {
    fs::path dir(params_.dir);
    if (dir.is_relative()) dir = fs::path(ctx.pipeline_dir()) / dir;
    path_ = dir.lexically_normal().string();
    RecordingMeta meta;
    try {
      meta = read_recording_meta(path_);
    } catch (const std::exception& e) {
      throw ConfigError(e.what(), "dir");
    }
    for (const auto& wanted : params_.topics) {
      bool found = false;
      for (const auto& t : meta.topics) found |= t.topic == wanted;
      if (!found) throw ConfigError("recording " + path_ + " has no topic '" + wanted + "'", "topics");
    }
    for (const auto& t : meta.topics) {
      if (t.topic.rfind("runtime/", 0) == 0) continue;
      const auto& wanted = params_.topics;
      if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), t.topic) == wanted.end()) continue;
      Stream s;
      try {
        s.reader = std::make_unique<RecordingTopicReader>(path_, t);  // checks the header now
      } catch (const std::exception& e) {
        throw ConfigError(e.what(), "dir");
      }
      s.port = ctx.add_output(t.topic, t.type, t.topic);
      streams_.push_back(std::move(s));
    }
    ctx.request_realtime_speed(params_.speed);
  }

  void process(Context& ctx) override {
    if (!started_) {
      started_ = true;
      for (auto& s : streams_) advance(s, ctx);
    }
    const Time now = ctx.now();
    for (auto& s : streams_) {
      while (s.next && delivery(*s.next) == now) {
        Message m = std::move(*s.next);
        ctx.publish(s.port, m.t, std::move(m.payload), m.t_avail);
        advance(s, ctx);
      }
    }
    std::optional<Time> soonest;
    for (const auto& s : streams_) {
      if (s.next && (!soonest || delivery(*s.next) < *soonest)) soonest = delivery(*s.next);
    }
    if (soonest) ctx.wake_at(*soonest);
  }

 private:
  struct Stream {
    std::unique_ptr<RecordingTopicReader> reader;
    OutputPort port;
    std::optional<Message> next;
    Time last = std::numeric_limits<Time>::min();
    std::uint64_t dropped = 0;
  };

  static Time delivery(const Message& m) { return m.t_avail; }

  /// Reads the stream's next deliverable row, dropping rows that go back in time.
  void advance(Stream& s, Context& ctx) {
    while (true) {
      s.next = s.reader->next();
      if (!s.next) {
        if (!s.reader->truncation_warning().empty()) {
          spdlog::warn("{}", s.reader->truncation_warning());
          ctx.event(s.reader->truncation_warning());
          ctx.count_drop();  // the half row: counted in the node's `dropped`
        }
        return;
      }
      const Time d = delivery(*s.next);
      if (d >= ctx.now() && d >= s.last) {
        s.last = d;
        return;
      }
      ++s.dropped;
      ctx.count_drop();
      ctx.event("topic " + s.reader->topic().topic + ": row at t=" + format_time(s.next->t) +
                " is out of order and was dropped (" + std::to_string(s.dropped) + " so far)");
    }
  }

  ReplayParams params_;
  std::string path_;
  std::vector<Stream> streams_;
  bool started_ = false;
};

const KindDescriptor kKinds[] = {
    kind<RecordingReplay>("replay.recording", "re-publishes a recorded run under its original topic names"),
};

}  // namespace

}  // namespace tipcast::replay

TIPCAST_PLUGIN("replay", "0.1.0", tipcast::replay::kKinds)
