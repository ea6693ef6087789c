// faults.camera: spoils a camera stream (frames, or any stream of one message type) on
// purpose: an outage, frames delivered out of order and twice, a lag that jumps.
//
//   in (type; image by default) --> [faults.camera] --> out (type)  the same messages, spoiled
//
// Every message keeps its capture time `t` and payload (an image's pixels are shared, not
// copied). What happens to a message captured at `t`, in this order:
//
//   outage      outage_start <= t < outage_start + outage_duration: withheld (not delivered,
//               counted in `dropped`). An event when the first one is withheld and one when
//               frames flow again, with the count.
//   lag jump    t >= lag_jump_at (when lag_jump > 0): delivered lag_jump s later than it
//               arrived (the camera's lag of 0.1 s becomes 0.1 + lag_jump). An event for
//               the first one.
//   disorder    with probability `disorder` (for disorder_from <= t < disorder_until): held
//               back and delivered right after the next message, so the two arrive swapped
//               (one message is held at a time; one held longer than 0.25 s, when nothing
//               follows, is delivered on its own then).
//   duplicate   with probability `duplicate` (same window): delivered a second time right
//               after itself, with the same `t`, `t_avail` and payload.
//
// The draws come from the node's seed (the pipeline's seed and the node's name), two per
// message in the window whatever the probabilities, so a run is repeated exactly by its seed
// and changing one probability does not move the other fault's choices. The end of the
// disorder window, and every `report_interval` s of capture time when something changed,
// publish an event with the counts so far: messages, withheld, delayed, reordered,
// duplicated. Withheld messages are also the node's `dropped` in the run summary.
#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <string>

#include "kinds.hpp"
#include "tipcast/sdk/node.hpp"

namespace tipcast::faults {

namespace {

std::vector<std::string> carried_types() {
  return {"scalar", "vector3", "count", "image", "truth", "estimate", "prediction"};
}

constexpr double kMaxHold = 0.25;  // s a held message waits for one to overtake it

struct CameraFaultParams {
  std::string type = "image";
  double outage_start = 0.0;
  double outage_duration = 0.0;
  double lag_jump_at = 0.0;
  double lag_jump = 0.0;
  double disorder = 0.0;
  double duplicate = 0.0;
  double disorder_from = 0.0;
  double disorder_until = 1e9;
  double report_interval = 5.0;

  static void describe(FieldList<CameraFaultParams>& f) {
    using P = CameraFaultParams;
    f.field(&P::type, "type", "message type carried (in and out)").choices(carried_types());
    f.field(&P::outage_start, "outage_start", "capture time at which the outage begins").unit("s").range(0, 1e9);
    f.field(&P::outage_duration, "outage_duration", "length of the outage (0: none)").unit("s").range(0, 1e9);
    f.field(&P::lag_jump_at, "lag_jump_at", "capture time from which messages are delivered later").unit("s").range(0, 1e9);
    f.field(&P::lag_jump, "lag_jump", "extra delivery lag from lag_jump_at on (0: none)").unit("s").range(0, 10);
    f.field(&P::disorder, "disorder", "probability that a message is delivered after the next one").range(0, 1);
    f.field(&P::duplicate, "duplicate", "probability that a message is delivered twice").range(0, 1);
    f.field(&P::disorder_from, "disorder_from", "disorder and duplicates apply from this capture time").unit("s").range(0, 1e9);
    f.field(&P::disorder_until, "disorder_until", "... until this capture time").unit("s").range(0, 1e9);
    f.field(&P::report_interval, "report_interval", "how often the counts are published as an event (0: never)").unit("s").range(0, 1e9);
  }
  std::optional<FieldProblem> validate() const {
    if (disorder_until < disorder_from) return FieldProblem{"disorder_until", "is before disorder_from"};
    return std::nullopt;
  }
};

class CameraFaults final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.params(params_, "camera faults");
    in_ = spec.input("in", MessageType::image).describe("the camera stream (rig/camera), t = capture time");
  }

  void configure(ConfigureContext& ctx) override {
    const MessageType t = *message_type_from_name(params_.type);
    ctx.set_input_type(in_, t);
    out_ = ctx.add_output("out", t);
  }

  void process(Context& ctx) override {
    if (!gen_) gen_.emplace(ctx.seed());
    if (!ctx.has_input()) {  // a held message's deadline
      if (held_ && ctx.now() >= held_deadline_) release_held(ctx, false);
      return;
    }
    const Message& m = ctx.input();
    const double t = time_to_seconds(m.t);
    if (params_.report_interval > 0 && t >= next_report_) {
      const std::string now = tally();
      if (now != last_tally_ && messages_ > 0) ctx.event("so far: " + now);
      last_tally_ = now;
      next_report_ = (std::floor(t / params_.report_interval) + 1) * params_.report_interval;
    }
    ++messages_;
    if (params_.outage_duration > 0 && t >= params_.outage_start && t < params_.outage_start + params_.outage_duration) {
      if (withheld_in_outage_ == 0)
        ctx.event("outage from t=" + std::to_string(t) + " s for " + std::to_string(params_.outage_duration) +
                  " s: withholding frames");
      ++withheld_;
      ++withheld_in_outage_;
      ctx.count_drop();
      return;
    }
    if (withheld_in_outage_ > 0 && !outage_ended_) {
      outage_ended_ = true;
      ctx.event("outage over at t=" + std::to_string(t) + " s, " + std::to_string(withheld_in_outage_) +
                " frames withheld");
    }
    Time deliver = ctx.now();
    if (params_.lag_jump > 0 && t >= params_.lag_jump_at) {
      if (lagged_ == 0)
        ctx.event("lag jump at t=" + std::to_string(t) + " s: frames delivered " +
                  std::to_string(params_.lag_jump) + " s later from now on");
      ++lagged_;
      deliver += seconds_to_time(params_.lag_jump);
    }
    bool hold = false, twice = false;
    const bool window_over = t >= params_.disorder_until && !disorder_over_ && (params_.disorder > 0 || params_.duplicate > 0);
    if (t >= params_.disorder_from && t < params_.disorder_until) {
      hold = uniform01(*gen_) < params_.disorder;
      twice = uniform01(*gen_) < params_.duplicate;
    }
    if (hold && !held_) {
      held_ = Held{m, deliver, twice};
      held_deadline_ = ctx.now() + seconds_to_time(kMaxHold);
      ctx.wake_at(held_deadline_);
      return;
    }
    deliver_one(ctx, m, deliver, twice);
    if (held_) release_held(ctx, true, deliver);
    if (window_over) {
      disorder_over_ = true;
      ctx.event("disorder window over at t=" + std::to_string(t) + " s: " + tally());
    }
  }

  void finish(Context& ctx) override {
    if (held_) {  // the run ended before anything overtook it
      ++withheld_;
      ctx.count_drop();
      held_.reset();
    }
  }

 private:
  std::string tally() const {
    return std::to_string(messages_) + " messages, " + std::to_string(withheld_) + " withheld, " + std::to_string(lagged_) +
           " delayed, " + std::to_string(reordered_) + " reordered, " + std::to_string(duplicated_) + " duplicated";
  }

  struct Held {
    Message msg;
    Time deliver;
    bool twice;
  };

  void deliver_one(Context& ctx, const Message& m, Time deliver, bool twice) {
    ctx.publish(out_, m.t, m.payload, deliver);
    if (twice) {
      if (duplicated_ == 0) ctx.event("first duplicate, capture t=" + std::to_string(time_to_seconds(m.t)) + " s");
      ++duplicated_;
      ctx.publish(out_, m.t, m.payload, deliver);
    }
  }

  /// Delivers the held message: after `after` (the one that overtook it), or on its own.
  void release_held(Context& ctx, bool overtaken, Time after = 0) {
    Held h = std::move(*held_);
    held_.reset();
    if (overtaken) {
      if (reordered_ == 0)
        ctx.event("first reordered frame, capture t=" + std::to_string(time_to_seconds(h.msg.t)) + " s");
      ++reordered_;
    }
    const Time deliver = std::max({h.deliver, after, ctx.now()});
    deliver_one(ctx, h.msg, deliver, h.twice);
  }

  InputPort in_;
  OutputPort out_;
  CameraFaultParams params_;

  std::optional<std::mt19937_64> gen_;
  std::optional<Held> held_;
  Time held_deadline_ = 0;
  bool outage_ended_ = false, disorder_over_ = false;
  double next_report_ = 0;
  std::string last_tally_;
  std::uint64_t messages_ = 0, withheld_ = 0, withheld_in_outage_ = 0, lagged_ = 0, reordered_ = 0, duplicated_ = 0;
};

}  // namespace

KindDescriptor camera_kind() {
  return kind<CameraFaults>("faults.camera",
                            "injects camera faults: an outage, out-of-order and duplicated frames, a jump in the lag");
}

}  // namespace tipcast::faults
