#include "tipcast/runtime.hpp"
#include "tipcast/param_json.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <queue>
#include <tuple>
#include <thread>

namespace tipcast {

namespace {

using SteadyClock = std::chrono::steady_clock;

/// A counter written by the run thread alone and read by others: relaxed loads and
/// stores are enough and avoid locked instructions on the hot path.
class Counter {
 public:
  void add(std::uint64_t n = 1) { v_.store(v_.load(std::memory_order_relaxed) + n, std::memory_order_relaxed); }
  std::uint64_t get() const { return v_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint64_t> v_{0};
};

/// Processing-time histogram in quarter-octave buckets: fixed memory, p99 to within 19%.
class TimingHistogram {
 public:
  static constexpr int kBuckets = 160;
  void add(std::uint64_t ns) {
    total_.add(ns);
    count_.add();
    buckets_[bucket(ns)].add();
  }
  double mean() const {
    const auto n = count_.get();
    return n ? static_cast<double>(total_.get()) / static_cast<double>(n) : 0.0;
  }
  double quantile(double q) const {
    const auto n = count_.get();
    if (n == 0) return 0.0;
    const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n)));
    std::uint64_t seen = 0;
    for (int b = 0; b < kBuckets; ++b) {
      seen += buckets_[b].get();
      if (seen >= rank) return upper(b);
    }
    return upper(kBuckets - 1);
  }

 private:
  // Bucket 4*floor(log2 ns) + the next two bits: integer operations only, it is on the hot path.
  static int bucket(std::uint64_t ns) {
    if (ns < 4) return static_cast<int>(ns);
    const int msb = 63 - std::countl_zero(ns);
    const int b = 4 * msb + static_cast<int>((ns >> (msb - 2)) & 3u);
    return std::min(b, kBuckets - 1);
  }
  static double upper(int b) {
    if (b < 4) return static_cast<double>(b + 1);
    const int msb = b / 4;
    return std::ldexp(1.0 + static_cast<double>(b % 4 + 1) / 4.0, msb);
  }
  Counter total_, count_;
  std::array<Counter, kBuckets> buckets_{};
};

struct InputState {
  std::size_t pending = 0;  ///< published, not yet delivered
  std::size_t to_skip = 0;  ///< oldest pending messages dropped by drop_oldest
};

struct NodeState {
  Counter in, out, dropped, rejected, errors, wakeups, warnings;
  std::uint64_t calls = 0;  ///< process() calls, for the timing sample choice
  std::atomic<bool> device_opened{false};  ///< Context::device_opened() was called
  TimingHistogram timing;
  std::vector<InputState> inputs;
};

/// A scheduled delivery (message in a slab slot, to a topic) or wake-up (of a node).
struct Entry {
  Time time;
  std::uint64_t order;  ///< scheduling counter: the deterministic tie-break
  std::int32_t topic;   ///< -1 for a wake-up
  std::int32_t target;  ///< slab slot for a delivery, node index for a wake-up
  bool operator>(const Entry& o) const { return time != o.time ? time > o.time : order > o.order; }
};

/// A line the console saw once (a warning, or a skipped fault), and how often it came.
struct LoggedLine {
  int node;
  bool warning;      ///< Context::warn (else a fault skipped under on_error: skip)
  std::string text;  ///< the warning's text, or the fault's what()
  std::string line;  ///< what was logged the first time
  std::uint64_t count = 1;
};

struct PendingChange {
  int node;
  std::string param;
  ParamValue value;
};

}  // namespace

namespace detail {
struct RuntimeImpl;
}

namespace {

class RunContext final : public Context {
 public:
  explicit RunContext(detail::RuntimeImpl& rt) : rt_(rt) {}
  Time now() const override;
  Time end_time() const override;
  bool has_input() const override { return input_ != nullptr; }
  int input_index() const override { return input_index_; }
  const Message& input() const override;
  void publish(OutputPort port, Time t, Payload payload, std::optional<Time> t_avail) override;
  void wake_at(Time t) override;
  std::uint64_t seed() const override;
  void event(std::string text) override;
  void warn(std::string text) override;
  void device_opened() override;
  void warn_again(const std::string& text) override;
  const std::string& node_name() const override;
  void count_drop(std::uint64_t n) override;
  std::function<void()> waker() override;

  int node_ = -1;
  const Message* input_ = nullptr;
  int input_index_ = -1;
  bool finishing_ = false;

 private:
  detail::RuntimeImpl& rt_;
};

}  // namespace

namespace detail {

/// What a waker (Context::waker) holds: the runtime, or null once it is gone, so a device
/// thread outliving the run calls into nothing.
struct AsyncWakeTarget {
  std::mutex guard;
  RuntimeImpl* rt = nullptr;
};

struct RuntimeImpl {
  Graph graph;
  RunOptions options;
  std::vector<NodeState> states;
  std::vector<std::uint64_t> topic_seq;
  std::vector<TopicObserver> observers;
  std::vector<ParameterObserver> parameter_observers;

  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  std::vector<Message> slab;
  std::vector<std::int32_t> free_slots;
  std::uint64_t order = 0;
  std::atomic<Time> now{0};
  std::atomic<bool> running{false};
  // Live lateness for other threads; the run loop's own sums stay local.
  std::atomic<double> lateness_mean{0.0}, lateness_max{0.0};
  std::atomic<std::uint64_t> lateness_count{0};

  std::atomic<bool> stop_requested{false};
  std::atomic<bool> has_changes{false};
  mutable std::mutex mutex;  // guards changes and param snapshot
  std::condition_variable wake_cv;
  std::vector<PendingChange> changes;
  bool loop_ended = false;  // under mutex: run()'s loop is over, no change can be applied any more
  std::vector<std::map<std::string, ParamValue>> param_snapshot;
  // Wake-ups asked for by nodes' own threads (guarded by `mutex`), see Context::waker.
  std::atomic<bool> has_async{false};
  std::vector<int> async_nodes;
  std::shared_ptr<AsyncWakeTarget> async_target = std::make_shared<AsyncWakeTarget>();
  SteadyClock::time_point async_wall_start{};
  // What went to the console once (run thread only): the lines in order, indexed by
  // (node, warning?, text).
  std::vector<LoggedLine> logged;
  std::map<std::tuple<int, bool, std::string>, std::size_t> logged_index;

  RunContext ctx{*this};

  RuntimeImpl(Graph g, RunOptions o) : graph(std::move(g)), options(std::move(o)) {
    states = std::vector<NodeState>(graph.nodes.size());
    for (std::size_t i = 0; i < graph.nodes.size(); ++i) states[i].inputs.resize(graph.nodes[i].inputs.size());
    topic_seq.assign(graph.topics.size(), 0);
    for (const auto& n : graph.nodes) param_snapshot.push_back(n.param_values);
    async_target->rt = this;
  }
  ~RuntimeImpl() {
    std::lock_guard lock(async_target->guard);
    async_target->rt = nullptr;
  }
  RuntimeImpl(const RuntimeImpl&) = delete;
  RuntimeImpl& operator=(const RuntimeImpl&) = delete;

  /// Called by a node's thread through its waker.
  void request_async_wake(int node) {
    {
      std::lock_guard lock(mutex);
      if (std::find(async_nodes.begin(), async_nodes.end(), node) == async_nodes.end()) async_nodes.push_back(node);
      has_async.store(true);
    }
    wake_cv.notify_all();
  }

  /// Schedules the wake-ups the nodes' threads asked for: at the wall-clock time in
  /// realtime mode (never before now), at now in fast mode.
  void take_async_wakes() {
    std::vector<int> todo;
    {
      std::lock_guard lock(mutex);
      todo.swap(async_nodes);
      has_async.store(false);
    }
    Time at = now.load(std::memory_order_relaxed);
    if (options.clock == ClockMode::realtime) {
      const double wall_ns = std::chrono::duration<double, std::nano>(SteadyClock::now() - async_wall_start).count();
      at = std::max(at, static_cast<Time>(wall_ns * options.realtime_speed));
    }
    for (const int node : todo) queue.push(Entry{at, order++, -1, node});
  }

  std::int32_t store(Message&& m) {
    if (!free_slots.empty()) {
      const std::int32_t slot = free_slots.back();
      free_slots.pop_back();
      slab[slot] = std::move(m);
      return slot;
    }
    slab.push_back(std::move(m));
    return static_cast<std::int32_t>(slab.size() - 1);
  }

  /// Publishes on a topic: counts, checks and schedules the delivery at t_avail.
  void publish(int producer, int topic_index, Message&& m) {
    Topic& topic = graph.topics[topic_index];
    if (!payload_is_finite(m.payload)) {
      if (producer >= 0) {
        states[producer].rejected.add();
        states[producer].dropped.add();
      }
      return;
    }
    m.seq = topic_seq[topic_index]++;
    if (producer >= 0) states[producer].out.add();
    if (topic.subscribers.empty() && observers.empty()) return;
    for (const Subscriber& s : topic.subscribers) {
      InputState& in = states[s.node].inputs[s.input];
      const InputBinding& binding = graph.nodes[s.node].inputs[s.input];
      if (++in.pending > binding.queue_size && binding.policy == QueuePolicy::drop_oldest) {
        --in.pending;
        ++in.to_skip;
        states[s.node].dropped.add();
      }
    }
    const Time at = m.t_avail;
    queue.push(Entry{at, order++, topic_index, store(std::move(m))});
  }

  /// Logs `line` the first time `node` reports `text` (a warning, or a skipped fault's
  /// what()); later repeats are only counted, and reported by log_repeats().
  void log_once(int node, bool warning, const std::string& text, const std::string& line) {
    const auto [it, fresh] = logged_index.try_emplace({node, warning, text}, logged.size());
    if (!fresh) {
      ++logged[it->second].count;
      return;
    }
    logged.push_back(LoggedLine{node, warning, text, line});
    if (options.log_warning) options.log_warning(line);
  }

  /// At the end of the run: one line per logged text that came again, with its count.
  void log_repeats() const {
    if (!options.log_warning) return;
    for (const LoggedLine& l : logged) {
      if (l.count < 2) continue;
      const GraphNode& g = graph.nodes[l.node];
      const std::string times = std::to_string(l.count - 1) + " more time" + (l.count == 2 ? "" : "s") + ", " +
                                std::to_string(l.count) + " in all";
      if (l.warning) {
        options.log_warning(g.name + ": " + l.text + " (repeated " + times + ")");
      } else {
        options.log_warning("node '" + g.name + "' (" + g.kind->descriptor->kind + ") failed again: " + l.text +
                            " (skipped; " + times + ")");
      }
    }
  }

  void publish_event(int producer, std::string text) {
    Message m;
    m.t = m.t_avail = now.load(std::memory_order_relaxed);
    m.payload = make_event(std::move(text));
    publish(producer, 0, std::move(m));
  }

  /// Calls a node's process() with the context set up; returns false when the run must stop.
  bool call(int node, const Message* input, int input_index, RunResult& result) {
    GraphNode& g = graph.nodes[node];
    NodeState& st = states[node];
    ctx.node_ = node;
    ctx.input_ = input;
    ctx.input_index_ = input_index;
    // Reading the clock twice costs about as much as a hop, so after the first 256 calls a
    // node's processing time is sampled on every 8th call (by count: deterministic, and
    // unbiased for mean and p99 as the choice does not depend on the message).
    const bool timed = st.calls < 256 || (st.calls & 7u) == 0;
    ++st.calls;
    const auto start = timed ? SteadyClock::now() : SteadyClock::time_point{};
    try {
      g.node->process(ctx);
    } catch (const std::exception& e) {
      return fault(node, e.what(), result);
    } catch (...) {
      return fault(node, "unknown exception", result);
    }
    if (timed) {
      st.timing.add(static_cast<std::uint64_t>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(SteadyClock::now() - start).count()));
    }
    return true;
  }

  bool fault(int node, const std::string& what, RunResult& result) {
    GraphNode& g = graph.nodes[node];
    states[node].errors.add();
    const std::string msg = "node '" + g.name + "' (" + g.kind->descriptor->kind + ") failed at t=" +
                            format_time(now.load(std::memory_order_relaxed)) + ": " + what;
    if (g.on_error == ErrorPolicy::skip) {
      log_once(node, false, what, msg + " (skipped)");
      publish_event(node, msg + " (skipped)");
      return true;
    }
    result.ok = false;
    result.error = msg;
    publish_event(node, msg);
    return false;
  }

  void apply_changes() {
    std::vector<PendingChange> todo;
    {
      std::lock_guard lock(mutex);
      todo.swap(changes);
      has_changes.store(false);
    }
    for (auto& c : todo) {
      GraphNode& g = graph.nodes[c.node];
      const ParamSpec* spec = g.spec.find_param(c.param);
      ParamValue old_value = g.param_values[c.param];
      const std::string old = param_value_text(old_value);
      spec->assign(c.value);
      g.param_values[c.param] = c.value;
      ctx.node_ = c.node;
      try {
        g.node->on_parameter_changed(c.param);
      } catch (const std::exception& e) {
        publish_event(c.node, "node '" + g.name + "': on_parameter_changed(" + c.param + ") threw: " + e.what());
      }
      if (!parameter_observers.empty()) {
        const ParameterChange change{g.name, c.param, std::move(old_value), c.value, now.load()};
        for (const auto& obs : parameter_observers) obs(change);
      }
      publish_event(-1, "param " + g.name + "." + c.param + " = " + param_value_text(c.value) + " (was " + old + ")");
    }
  }

  void deliver(const Entry& e, RunResult& result, bool& keep_going) {
    if (e.topic < 0) {
      states[e.target].wakeups.add();
      keep_going = call(e.target, nullptr, -1, result);
      return;
    }
    // Move the message out so the slot can be reused by what this delivery publishes.
    const Message msg = std::move(slab[e.target]);
    free_slots.push_back(e.target);
    const Topic& topic = graph.topics[e.topic];
    for (const auto& obs : observers) obs(e.topic, topic, msg);
    for (const Subscriber& s : topic.subscribers) {
      InputState& in = states[s.node].inputs[s.input];
      if (in.to_skip > 0) {
        --in.to_skip;
        continue;
      }
      --in.pending;
      states[s.node].in.add();
      if (!call(s.node, &msg, s.input, result)) {
        keep_going = false;
        return;
      }
    }
  }

  RunResult run() {
    RunResult result;
    if (const Diagnostics refused = check_run(graph, options); !refused.empty()) {
      result.ok = false;
      result.error = refused.items().front().message;
      result.nodes = snapshot();
      return result;
    }
    running.store(true);
    const auto wall_start = SteadyClock::now();
    async_wall_start = wall_start;
    const Time end = options.duration;
    for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
      if (graph.nodes[i].spec.is_source()) queue.push(Entry{0, order++, -1, static_cast<std::int32_t>(i)});
    }
    double lateness_sum = 0.0;
    std::uint64_t lateness_n = 0;
    auto next_progress = wall_start;
    // Realtime lateness events: when the last one was, and each node's busy time then.
    auto last_late_event = wall_start;
    bool late_event_due = false;
    double late_event_lateness = 0.0;
    std::vector<double> busy_at_last_event(graph.nodes.size(), 0.0);
    bool first_late_event = true;
    std::uint64_t events = 0;
    bool keep_going = true;
    while (keep_going && !queue.empty()) {
      if (has_changes.load(std::memory_order_relaxed)) apply_changes();
      if (has_async.load(std::memory_order_relaxed)) take_async_wakes();
      if (stop_requested.load(std::memory_order_relaxed)) {
        result.interrupted = true;
        break;
      }
      const Entry e = queue.top();
      if (e.time > end) break;
      if (options.clock == ClockMode::realtime) {
        const auto target = wall_start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                             static_cast<double>(e.time) / options.realtime_speed));
        auto wall = SteadyClock::now();
        if (wall < target) {
          std::unique_lock lock(mutex);
          wake_cv.wait_until(lock, target, [&] { return stop_requested.load() || has_changes.load() || has_async.load(); });
          wall = SteadyClock::now();
          if (wall < target) continue;  // woken for a change or a stop: handle it first
        }
        // Lateness includes the oversleep after a wait, not only deliveries already late.
        const double late = std::chrono::duration<double>(wall - target).count();
        lateness_sum += late;
        ++lateness_n;
        result.max_lateness_s = std::max(result.max_lateness_s, late);
        lateness_mean.store(lateness_sum / static_cast<double>(lateness_n), std::memory_order_relaxed);
        lateness_max.store(result.max_lateness_s, std::memory_order_relaxed);
        lateness_count.store(lateness_n, std::memory_order_relaxed);
        if (options.late_event_s > 0 && late >= options.late_event_s &&
            (first_late_event || std::chrono::duration<double>(wall - last_late_event).count() >=
                                     options.late_event_interval_s)) {
          late_event_due = true;  // published after this delivery, so the queue's top stays `e`
          late_event_lateness = late;
        }
      }
      queue.pop();
      now.store(e.time, std::memory_order_relaxed);
      deliver(e, result, keep_going);
      if (late_event_due) {
        late_event_due = false;
        const auto wall = SteadyClock::now();
        const double window_s = std::chrono::duration<double>(wall - last_late_event).count();
        const auto busy = busy_ns();
        double ns = 0.0;
        const int n = busiest(busy, busy_at_last_event, ns);
        char num[96];
        std::snprintf(num, sizeof num, "%.3f", late_event_lateness);
        std::string msg = std::string("realtime: ") + num + " s behind the wall clock";
        if (n >= 0) {
          std::snprintf(num, sizeof num, "%.0f%% of the last %.3f s of wall time (%llu calls so far)",
                        window_s > 0 ? 100.0 * ns * 1e-9 / window_s : 0.0, window_s,
                        static_cast<unsigned long long>(states[n].calls));
          // Built as a string: node and kind names have no length limit.
          msg += "; node '" + graph.nodes[n].name + "' (" + graph.nodes[n].kind->descriptor->kind + ") took " + num;
        }
        publish_event(-1, msg);
        ++result.late_events;
        busy_at_last_event = busy;
        last_late_event = wall;
        first_late_event = false;
      }
      if (options.progress && (++events & 1023) == 0) {
        const auto wall = SteadyClock::now();
        if (wall >= next_progress) {
          options.progress(e.time, end);
          next_progress = wall + std::chrono::milliseconds(200);
        }
      }
    }
    {
      // The loop is over: a change accepted but never applied is dropped, and the snapshot
      // (which showed it from acceptance on) goes back to what the nodes really had; later
      // writes are refused (set_parameter: run ended).
      std::lock_guard lock(mutex);
      loop_ended = true;
      changes.clear();
      has_changes.store(false);
      for (std::size_t i = 0; i < graph.nodes.size(); ++i) param_snapshot[i] = graph.nodes[i].param_values;
    }
    if (!result.ok) {
      // A fault under `on_error: stop` ends the loop before the event announcing it is
      // delivered: hand the events due by now to the observers (the recording, the
      // monitor) all the same, so a recording says why it ends.
      const Time stopped = now.load(std::memory_order_relaxed);
      while (!queue.empty() && queue.top().time <= stopped) {
        const Entry e = queue.top();
        queue.pop();
        if (e.topic != 0) continue;
        for (const auto& obs : observers) obs(e.topic, graph.topics[0], slab[e.target]);
      }
    }
    if (keep_going && !result.interrupted && result.ok) now.store(end);
    ctx.finishing_ = true;
    for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
      ctx.node_ = static_cast<int>(i);
      ctx.input_ = nullptr;
      try {
        graph.nodes[i].node->finish(ctx);
      } catch (const std::exception& ex) {
        if (result.ok) {
          result.ok = false;
          result.error = "node '" + graph.nodes[i].name + "' failed in finish: " + ex.what();
        }
      }
    }
    log_repeats();
    if (options.progress) options.progress(now.load(), end);
    result.sim_end = now.load();
    result.wall_s = std::chrono::duration<double>(SteadyClock::now() - wall_start).count();
    result.mean_lateness_s = lateness_n ? lateness_sum / static_cast<double>(lateness_n) : 0.0;
    result.nodes = snapshot();
    for (const NodeStats& s : result.nodes) {
      result.warnings += s.warnings;
      if (s.device && !s.device_opened) result.devices_never_opened.push_back(s.name);
    }
    if (!result.devices_never_opened.empty() && !options.allow_missing_devices && result.ok && !result.interrupted) {
      result.ok = false;
      result.error = missing_devices_error(result.devices_never_opened);
    }
    for (const LoggedLine& l : logged) {
      if (l.warning) {
        result.warning_texts.push_back(WarningCount{graph.nodes[l.node].name, l.text, l.count});
      } else {
        result.skipped_faults += l.count;
      }
    }
    {
      double ns = 0.0;
      const int n = busiest(busy_ns(), {}, ns);
      if (n >= 0) {
        result.busiest_node = graph.nodes[n].name;
        result.busiest_share = result.wall_s > 0 ? ns * 1e-9 / result.wall_s : 0.0;
      }
    }
    for (const auto& g : graph.nodes) {
      if (const Metrics m = g.node->metrics(); !m.empty()) {
        nlohmann::json report = nlohmann::json::object();
        for (const Metric& figure : m) report[figure.name] = param_value_to_json(figure.value);
        result.metrics[g.name] = std::move(report);
      }
    }
    running.store(false);
    return result;
  }

  /// "device nodes never opened their device: motor (devices.arduino_motor), ...".
  std::string missing_devices_error(const std::vector<std::string>& names) const {
    std::string list;
    for (const auto& name : names) {
      const GraphNode& g = graph.nodes[graph.find_node(name)];
      list += (list.empty() ? "" : ", ") + g.name + " (" + g.kind->descriptor->kind + ")";
    }
    return std::string(names.size() == 1 ? "a device node never opened its device: "
                                          : "device nodes never opened their devices: ") +
           list + " (the reasons are in the warnings above and on " + kEventsTopic +
           "); --allow-missing-devices runs without them";
  }

  /// Estimated wall time (ns) spent in each node's process() so far: the sampled mean
  /// times the calls.
  std::vector<double> busy_ns() const {
    std::vector<double> out(states.size());
    for (std::size_t i = 0; i < states.size(); ++i) out[i] = states[i].timing.mean() * static_cast<double>(states[i].calls);
    return out;
  }

  /// Index of the node with the most time in `now` minus `before` (-1 if none).
  static int busiest(const std::vector<double>& now_ns, const std::vector<double>& before_ns, double& ns) {
    int best = -1;
    ns = 0.0;
    for (std::size_t i = 0; i < now_ns.size(); ++i) {
      const double d = now_ns[i] - (i < before_ns.size() ? before_ns[i] : 0.0);
      if (d > ns) {
        ns = d;
        best = static_cast<int>(i);
      }
    }
    return best;
  }

  std::vector<NodeStats> snapshot() const {
    std::vector<NodeStats> out;
    for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
      const NodeState& s = states[i];
      NodeStats st;
      st.name = graph.nodes[i].name;
      st.kind = graph.nodes[i].kind->descriptor->kind;
      st.in = s.in.get();
      st.out = s.out.get();
      st.dropped = s.dropped.get();
      st.rejected_nonfinite = s.rejected.get();
      st.errors = s.errors.get();
      st.wakeups = s.wakeups.get();
      st.warnings = s.warnings.get();
      st.device = graph.nodes[i].spec.is_device();
      st.device_opened = s.device_opened.load(std::memory_order_relaxed);
      st.mean_ns = s.timing.mean();
      st.p99_ns = s.timing.quantile(0.99);
      out.push_back(std::move(st));
    }
    return out;
  }
};
}  // namespace detail

namespace {

Time RunContext::now() const { return rt_.now.load(std::memory_order_relaxed); }
Time RunContext::end_time() const { return rt_.options.duration; }

const Message& RunContext::input() const {
  if (!input_) throw std::logic_error("input() called during a wake-up");
  return *input_;
}

void RunContext::publish(OutputPort port, Time t, Payload payload, std::optional<Time> t_avail) {
  const GraphNode& g = rt_.graph.nodes[node_];
  if (finishing_) throw std::logic_error("publish() called from finish()");
  if (port.index < 0 || port.index >= static_cast<int>(g.output_topics.size())) {
    throw std::logic_error("publish() on an undeclared output port");
  }
  const auto expected = g.spec.outputs()[port.index].type;
  if (static_cast<MessageType>(payload.index()) != expected) {
    throw std::logic_error("output '" + g.spec.outputs()[port.index].name + "' is " +
                           std::string(message_type_name(expected)) + ", published " +
                           std::string(message_type_name(static_cast<MessageType>(payload.index()))));
  }
  const Time current = now();
  const Time avail = t_avail.value_or(current);
  if (avail < current) {
    throw std::logic_error("output '" + g.spec.outputs()[port.index].name + "' published with t_avail " +
                           format_time(avail) + " before now " + format_time(current));
  }
  Message m;
  m.t = t;
  m.t_avail = avail;
  m.payload = std::move(payload);
  rt_.publish(node_, g.output_topics[port.index], std::move(m));
}

void RunContext::wake_at(Time t) {
  if (finishing_) return;
  const Time current = now();
  if (t < current) throw std::logic_error("wake_at(" + format_time(t) + ") is before now " + format_time(current));
  rt_.queue.push(Entry{t, rt_.order++, -1, node_});
}

std::uint64_t RunContext::seed() const { return rt_.graph.nodes[node_].seed; }

void RunContext::event(std::string text) {
  if (finishing_) return;
  rt_.publish_event(node_, rt_.graph.nodes[node_].name + ": " + text);
}

void RunContext::warn(std::string text) {
  rt_.states[node_].warnings.add();
  const std::string line = rt_.graph.nodes[node_].name + ": " + text;
  rt_.log_once(node_, true, text, line);
  if (!finishing_) rt_.publish_event(node_, line);
}

void RunContext::warn_again(const std::string& text) {
  const auto it = rt_.logged_index.find({node_, true, text});
  if (it == rt_.logged_index.end()) {
    warn(text);
    return;
  }
  rt_.states[node_].warnings.add();
  ++rt_.logged[it->second].count;
}

void RunContext::device_opened() { rt_.states[node_].device_opened.store(true, std::memory_order_relaxed); }

const std::string& RunContext::node_name() const { return rt_.graph.nodes[node_].name; }

void RunContext::count_drop(std::uint64_t n) { rt_.states[node_].dropped.add(n); }

std::function<void()> RunContext::waker() {
  return [target = rt_.async_target, node = node_] {
    std::lock_guard lock(target->guard);
    if (target->rt) target->rt->request_async_wake(node);
  };
}

}  // namespace

Diagnostics check_run(const Graph& graph, const RunOptions& options) {
  Diagnostics out;
  if (options.clock != ClockMode::fast) return out;
  for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
    const GraphNode& g = graph.nodes[i];
    if (!g.spec.is_device()) continue;
    SourcePos pos{graph.config.file, 0, 0};
    for (const NodeConfig& n : graph.config.nodes) {
      if (n.name == g.name) pos = n.kind_pos.line > 0 ? n.kind_pos : n.pos;
    }
    out.error(pos, "node '" + g.name + "' (" + g.kind->descriptor->kind +
                       ") talks to real hardware and needs the realtime clock, but this run is on the fast clock "
                       "(--fast, or clock: fast); use --realtime or clock: realtime");
  }
  return out;
}

Runtime::Runtime(Graph graph, RunOptions options) : impl_(std::make_unique<detail::RuntimeImpl>(std::move(graph), std::move(options))) {}
Runtime::~Runtime() = default;

const Graph& Runtime::graph() const { return impl_->graph; }

void Runtime::add_observer(TopicObserver observer) { impl_->observers.push_back(std::move(observer)); }

void Runtime::add_parameter_observer(ParameterObserver observer) {
  impl_->parameter_observers.push_back(std::move(observer));
}

RunResult Runtime::run() { return impl_->run(); }

std::optional<std::string> Runtime::set_parameter(const std::string& node, const std::string& param,
                                                  const ParamValue& value) {
  const int n = impl_->graph.find_node(node);
  if (n < 0) return "no node '" + node + "'";
  const ParamSpec* spec = impl_->graph.nodes[n].spec.find_param(param);
  if (!spec) return "node '" + node + "' has no parameter '" + param + "'";
  if (!spec->runtime) return "parameter '" + node + "." + param + "' cannot change while running";
  if (auto why = check_param_value(*spec, value)) return "parameter '" + node + "." + param + "' " + *why;
  {
    std::lock_guard lock(impl_->mutex);
    if (impl_->loop_ended) return "parameter '" + node + "." + param + "' cannot change: the run has ended";
    auto normalized = normalize_param_value(*spec, value);
    // The struct the parameter belongs to must stay valid with the other values as they
    // stand (the snapshot: accepted changes included).
    auto values = impl_->param_snapshot[n];
    values[param] = normalized;
    if (auto problem = impl_->graph.nodes[n].spec.check_groups(values)) {
      return "parameter '" + node + "." + param + "' cannot be " + param_value_text(normalized) + ": " +
             problem->field + " " + problem->message;
    }
    // Read-your-writes: the snapshot holds the accepted value from now on, so a reader
    // (the server's getParameters, /api/graph) never sees the old one after this returns.
    // The node gets it between two process() calls; every value here passed the same
    // validation, so what the node applies is always what the snapshot already says.
    impl_->param_snapshot[n][param] = normalized;
    impl_->changes.push_back(PendingChange{n, param, std::move(normalized)});
    impl_->has_changes.store(true);
  }
  impl_->wake_cv.notify_all();
  return std::nullopt;
}

std::map<std::string, ParamValue> Runtime::parameters(const std::string& node) const {
  const int n = impl_->graph.find_node(node);
  if (n < 0) return {};
  std::lock_guard lock(impl_->mutex);
  return impl_->param_snapshot[n];
}

void Runtime::request_stop() {
  impl_->stop_requested.store(true);
  impl_->wake_cv.notify_all();
}

std::vector<NodeStats> Runtime::stats() const { return impl_->snapshot(); }

Time Runtime::now() const { return impl_->now.load(std::memory_order_relaxed); }

LatenessStats Runtime::lateness() const {
  LatenessStats s;
  s.mean_s = impl_->lateness_mean.load(std::memory_order_relaxed);
  s.max_s = impl_->lateness_max.load(std::memory_order_relaxed);
  s.n = impl_->lateness_count.load(std::memory_order_relaxed);
  return s;
}

bool Runtime::running() const { return impl_->running.load(); }

}  // namespace tipcast
