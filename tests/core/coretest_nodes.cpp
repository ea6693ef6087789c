// Test-only node kinds for the core tests (plugin "coretest"). Built into
// build/tests/core_fixtures/, never into build/lib/tipcast/, so that neither the binary nor
// `tipcast plugins` sees them.
//
//   coretest.pattern  (source) --> out (scalar)
//       at t = k * period (k < count) publishes `burst` messages with values k*burst + j,
//       except that every `nan_every`-th value (1-based, 0: never) is NaN and every
//       `inf_every`-th is +inf.
//   coretest.busy     in (scalar) --> out (scalar)
//       spins `spin_us` microseconds of wall time per message, then forwards it.
//   coretest.hog      in (scalar) --> out (scalar)
//       allocates `chunk_mb` MiB per message, writes to it and keeps it: memory without
//       bound, until an allocation fails (std::bad_alloc out of process()).
//   coretest.warner   (source, no ports)
//       at t = k * period (k < count) warns `text`; at t = 0 it also warns `other` (unless
//       empty), and in finish() `at_finish` (unless empty).
#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "tipcast/sdk/plugin.hpp"

namespace {

using namespace tipcast;

struct PatternParams {
  std::int64_t count = 10;
  double period = 0.001;
  std::int64_t burst = 1;
  std::int64_t nan_every = 0;
  std::int64_t inf_every = 0;

  static void describe(FieldList<PatternParams>& f) {
    using P = PatternParams;
    f.field(&P::count, "count", "wake-ups that publish").min(0);
    f.field(&P::period, "period", "time between wake-ups").unit("s").range(1e-9, 1e6);
    f.field(&P::burst, "burst", "messages per wake-up").range(1, 1e6);
    f.field(&P::nan_every, "nan_every", "every N-th value is NaN (0: never)").min(0);
    f.field(&P::inf_every, "inf_every", "every N-th value is +inf (0: never)").min(0);
  }
};

class Pattern final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    out_ = spec.output("out", MessageType::scalar);
    spec.params(params_, "Pattern");
  }
  void process(Context& ctx) override {
    const Time t = static_cast<Time>(k_) * seconds_to_time(params_.period);
    if (t > ctx.now()) {
      ctx.wake_at(t);
      return;
    }
    for (std::int64_t j = 0; j < params_.burst; ++j) {
      const std::int64_t n = k_ * params_.burst + j;  // 0-based value index
      double v = static_cast<double>(n);
      if (params_.nan_every > 0 && (n + 1) % params_.nan_every == 0) v = std::numeric_limits<double>::quiet_NaN();
      if (params_.inf_every > 0 && (n + 1) % params_.inf_every == 0) v = std::numeric_limits<double>::infinity();
      ctx.publish(out_, t, Scalar{v});
    }
    if (++k_ < params_.count) ctx.wake_at(static_cast<Time>(k_) * seconds_to_time(params_.period));
  }

 private:
  OutputPort out_;
  PatternParams params_;
  std::int64_t k_ = 0;
};

struct BusyParams {
  double spin_us = 100.0;

  static void describe(FieldList<BusyParams>& f) {
    using P = BusyParams;
    f.field(&P::spin_us, "spin_us", "wall time spent per message").unit("us").range(0, 1e6);
  }
};

class Busy final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::scalar);
    out_ = spec.output("out", MessageType::scalar);
    spec.params(params_, "Busy");
  }
  void process(Context& ctx) override {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double, std::micro>(params_.spin_us);
    while (std::chrono::steady_clock::now() < until) {
    }
    const Message& m = ctx.input();
    ctx.publish(out_, m.t, m.payload);
  }

 private:
  InputPort in_;
  OutputPort out_;
  BusyParams params_;
};

struct HogParams {
  double chunk_mb = 16.0;

  static void describe(FieldList<HogParams>& f) {
    using P = HogParams;
    f.field(&P::chunk_mb, "chunk_mb", "memory kept per message").unit("MiB").range(0.001, 4096);
  }
};

class Hog final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::scalar);
    out_ = spec.output("out", MessageType::scalar);
    spec.params(params_, "Hog");
  }
  void process(Context& ctx) override {
    const auto bytes = static_cast<std::size_t>(params_.chunk_mb * 1024 * 1024);
    auto chunk = std::make_unique<char[]>(bytes);  // throws std::bad_alloc when the limit is hit
    std::memset(chunk.get(), 1, bytes);            // really use it (no lazy untouched pages)
    kept_.push_back(std::move(chunk));
    const Message& m = ctx.input();
    ctx.publish(out_, m.t, m.payload);
  }

 private:
  InputPort in_;
  OutputPort out_;
  HogParams params_;
  std::vector<std::unique_ptr<char[]>> kept_;
};

struct WarnerParams {
  std::int64_t count = 3;
  double period = 0.001;
  std::string text = std::string("input ignored: voltage below zero");
  std::string other = std::string("rest column not learned");
  std::string at_finish = std::string();

  static void describe(FieldList<WarnerParams>& f) {
    using P = WarnerParams;
    f.field(&P::count, "count", "wake-ups that warn `text`").min(0);
    f.field(&P::period, "period", "time between wake-ups").unit("s").range(1e-9, 1e6);
    f.field(&P::text, "text", "warned on every wake-up");
    f.field(&P::other, "other", "warned once at t = 0 (empty: never)");
    f.field(&P::at_finish, "at_finish", "warned in finish() (empty: never)");
  }
};

class Warner final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    spec.params(params_, "Warner");
  }
  void process(Context& ctx) override {
    if (k_ >= params_.count) return;
    ctx.warn(params_.text);
    if (k_ == 0 && !params_.other.empty()) ctx.warn(params_.other);
    if (++k_ < params_.count) ctx.wake_at(static_cast<Time>(k_) * seconds_to_time(params_.period));
  }
  void finish(Context& ctx) override {
    if (!params_.at_finish.empty()) ctx.warn(params_.at_finish);
  }

 private:
  WarnerParams params_;
  std::int64_t k_ = 0;
};

/// A band [low, high] (runtime-settable, low < high: a rule across two fields) and a
/// nested plain struct, for the tests of described parameter structs.
struct Edges {
  double low = -1.0, high = 1.0;
};
struct BandParams {
  Edges edges;
  std::string label = "band";

  static void describe(FieldList<BandParams>& f) {
    f.field(&BandParams::edges, &Edges::low, "low", "lower edge").unit("V").range(-100, 100).runtime();
    f.field(&BandParams::edges, &Edges::high, "high", "upper edge").unit("V").range(-100, 100).runtime();
    f.field(&BandParams::label, "label", "published with the clipped value's events");
  }
  std::optional<FieldProblem> validate() const {
    if (!(edges.low < edges.high)) return FieldProblem{"high", "must be above low"};
    return std::nullopt;
  }
};

/// out = in clipped to [low, high]; counts the on_parameter_changed calls it got.
class Band final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::scalar);
    out_ = spec.output("out", MessageType::scalar);
    spec.params(params_, "band");
  }
  void process(Context& ctx) override {
    const Message& m = ctx.input();
    ctx.publish(out_, m.t, Scalar{std::clamp(m.as<Scalar>().value, params_.edges.low, params_.edges.high)});
  }
  void on_parameter_changed(std::string_view name) override {
    if (params_.edges.low >= params_.edges.high) throw std::logic_error("an invalid band reached the node");
    (void)name;
  }

 private:
  InputPort in_;
  OutputPort out_;
  BandParams params_;
};

const KindDescriptor kKinds[] = {
    kind<Band>("coretest.band", "test node: clips to [low, high], a parameter struct with a rule across fields"),
    kind<Pattern>("coretest.pattern", "test source: counted values, bursts, NaN and inf on request"),
    kind<Busy>("coretest.busy", "test node: spins for a while per message"),
    kind<Hog>("coretest.hog", "test node: keeps chunk_mb MiB per message, without bound"),
    kind<Warner>("coretest.warner", "test node: warns the same text on every wake-up, another once"),
};

}  // namespace

TIPCAST_PLUGIN("coretest", "0.0.1", kKinds)
