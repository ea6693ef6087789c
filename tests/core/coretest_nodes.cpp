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
#include <chrono>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "tipcast/plugin.hpp"

namespace {

using namespace tipcast;

class Pattern final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    out_ = spec.output("out", MessageType::scalar);
    spec.param(count_, "count", 10, "wake-ups that publish").min(0);
    spec.param(period_, "period", 0.001, "time between wake-ups").unit("s").range(1e-9, 1e6);
    spec.param(burst_, "burst", 1, "messages per wake-up").range(1, 1e6);
    spec.param(nan_every_, "nan_every", 0, "every N-th value is NaN (0: never)").min(0);
    spec.param(inf_every_, "inf_every", 0, "every N-th value is +inf (0: never)").min(0);
  }
  void process(Context& ctx) override {
    const Time t = static_cast<Time>(k_) * seconds_to_time(period_);
    if (t > ctx.now()) {
      ctx.wake_at(t);
      return;
    }
    for (std::int64_t j = 0; j < burst_; ++j) {
      const std::int64_t n = k_ * burst_ + j;  // 0-based value index
      double v = static_cast<double>(n);
      if (nan_every_ > 0 && (n + 1) % nan_every_ == 0) v = std::numeric_limits<double>::quiet_NaN();
      if (inf_every_ > 0 && (n + 1) % inf_every_ == 0) v = std::numeric_limits<double>::infinity();
      ctx.publish(out_, t, Scalar{v});
    }
    if (++k_ < count_) ctx.wake_at(static_cast<Time>(k_) * seconds_to_time(period_));
  }

 private:
  OutputPort out_;
  Param<std::int64_t> count_, burst_, nan_every_, inf_every_;
  Param<double> period_;
  std::int64_t k_ = 0;
};

class Busy final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::scalar);
    out_ = spec.output("out", MessageType::scalar);
    spec.param(spin_us_, "spin_us", 100.0, "wall time spent per message").unit("us").range(0, 1e6);
  }
  void process(Context& ctx) override {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double, std::micro>(spin_us_.get());
    while (std::chrono::steady_clock::now() < until) {
    }
    const Message& m = ctx.input();
    ctx.publish(out_, m.t, m.payload);
  }

 private:
  InputPort in_;
  OutputPort out_;
  Param<double> spin_us_;
};

class Hog final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::scalar);
    out_ = spec.output("out", MessageType::scalar);
    spec.param(chunk_mb_, "chunk_mb", 16.0, "memory kept per message").unit("MiB").range(0.001, 4096);
  }
  void process(Context& ctx) override {
    const auto bytes = static_cast<std::size_t>(chunk_mb_.get() * 1024 * 1024);
    auto chunk = std::make_unique<char[]>(bytes);  // throws std::bad_alloc when the limit is hit
    std::memset(chunk.get(), 1, bytes);            // really use it (no lazy untouched pages)
    kept_.push_back(std::move(chunk));
    const Message& m = ctx.input();
    ctx.publish(out_, m.t, m.payload);
  }

 private:
  InputPort in_;
  OutputPort out_;
  Param<double> chunk_mb_;
  std::vector<std::unique_ptr<char[]>> kept_;
};

class Warner final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    spec.param(count_, "count", 3, "wake-ups that warn `text`").min(0);
    spec.param(period_, "period", 0.001, "time between wake-ups").unit("s").range(1e-9, 1e6);
    spec.param(text_, "text", std::string("input ignored: voltage below zero"), "warned on every wake-up");
    spec.param(other_, "other", std::string("rest column not learned"), "warned once at t = 0 (empty: never)");
    spec.param(at_finish_, "at_finish", std::string(), "warned in finish() (empty: never)");
  }
  void process(Context& ctx) override {
    if (k_ >= count_) return;
    ctx.warn(text_);
    if (k_ == 0 && !other_.get().empty()) ctx.warn(other_);
    if (++k_ < count_) ctx.wake_at(static_cast<Time>(k_) * seconds_to_time(period_));
  }
  void finish(Context& ctx) override {
    if (!at_finish_.get().empty()) ctx.warn(at_finish_);
  }

 private:
  Param<std::int64_t> count_;
  Param<double> period_;
  Param<std::string> text_, other_, at_finish_;
  std::int64_t k_ = 0;
};

const KindDescriptor kKinds[] = {
    kind<Pattern>("coretest.pattern", "test source: counted values, bursts, NaN and inf on request"),
    kind<Busy>("coretest.busy", "test node: spins for a while per message"),
    kind<Hog>("coretest.hog", "test node: keeps chunk_mb MiB per message, without bound"),
    kind<Warner>("coretest.warner", "test node: warns the same text on every wake-up, another once"),
};

}  // namespace

TIPCAST_PLUGIN("coretest", "0.0.1", kKinds)
