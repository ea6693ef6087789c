// tipcast_bench_server: fan-out of the monitoring server to loopback WebSocket clients while
// pipelines/default.yaml runs on the realtime clock in this process (Runtime + start_monitor,
// as `tipcast run` does), issue 17.
//
// Runs, each of --warmup plus --seconds of realtime (a fresh Runtime and server every time):
//   - 0 clients (the server is up, nobody subscribes): the pipeline's own lateness, the reference;
//   - 1, 5 and 20 clients subscribed to every channel the server advertises;
//   - 20 clients subscribed to /rig/accel alone (11 kHz);
// each client run with ServerOptions::coalesce on and off.
//
// What each figure is and how it is measured:
//   received   per client, the messages it got over those the pipeline published, summed over
//              its non-image channels (per-topic `seq` of the MessageData JSON: every seq
//              missing is a loss); the table shows the minimum over the clients. Image
//              channels (schemaName foxglove.CompressedImage, or tipcast.image before that) are
//              rate-limited by design and left out. Clients subscribe before the run starts,
//              so every message from seq 0 on is theirs.
//   latency    wall time of receipt (steady clock, in the client's read handler) minus the wall
//              time at which the runtime delivered the message, i.e. handed it to its observers
//              at its t_avail: an observer registered before the server's records that time per
//              (topic, seq). This is the server's and the network's share alone; the pipeline's
//              own lateness (its delivery after t_avail's wall time) is the next figure.
//              1 us resolution; p50, p99 and max over every message every client received
//              whose t_avail is past the warm-up (the first --warmup s: the pipeline's start-up
//              makes its first deliveries late whether clients are there or not).
//   lateness   the pipeline's realtime lateness: the same observer takes wall-now minus
//              t_avail mapped to wall time (run start + t_avail / speed) for every message it
//              sees, on the run thread (one steady_clock read and a histogram increment per
//              message: a few tens of ns), past the warm-up; p99 and max, and the p99 minus
//              the 0-client run's.
//              RunResult's max over every event is in the JSON too. runq: the pipeline
//              thread's time runnable but waiting for a CPU (schedstat's second field) during
//              the run: lateness with a large runq is CPU starvation (a loaded machine, or the
//              server's threads taking both cores), lateness without it is waiting on a lock.
//              The JSON has the same for the server's and the clients' threads.
//   server CPU the CPU time of the server's threads over the run and the drain that follows,
//              over the messages the clients received (all channels). The server's threads are
//              the threads that start_monitor() created (the tasks of /proc/self/task that
//              appear across it); their CPU is /proc/self/task/TID/schedstat's first field
//              (ns on the CPU). The hand-over in the server's observer runs on the pipeline
//              thread and is not in it.
//   msg/write  the server's MessageData frames per socket write (ServerStats::socket_writes;
//              "-" when the server does not count them).
//   errors     a client whose reading ends with an error (a frame it cannot parse, a close)
//              before the server is stopped is named after its row.
//   client CPU all client threads' CPU (CLOCK_THREAD_CPUTIME_ID, each on its own thread) as a
//              share of one core over the run: near 100 % per client thread means the clients,
//              not the server, set the pace.
// The clients share one io_context run by --client-threads threads (default 1): on a 2-core
// machine a thread per client would only add context switches between 20 threads, and one
// thread handles a client's frames in its read handler with no locking.
//
// Reference: every figure can be divided by the Eigen 2-state Kalman step measured in this
// process before and after the runs (benchmarks/reference_kalman.hpp, issue 22).
#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "reference_kalman.hpp"
#include "tipcast/loader.hpp"
#include "tipcast/runtime.hpp"
#include "tipcast/server/monitor.hpp"

namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

std::int64_t thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// Values in ns, counted in 1 us bins up to 100 ms and kept exactly beyond.
class Histogram {
 public:
  void add(std::int64_t ns) {
    ns = std::max<std::int64_t>(ns, 0);
    ++n_;
    max_ = std::max(max_, ns);
    const auto us = static_cast<std::size_t>(ns / 1000);
    if (us < kBins) {
      ++bins_[us];
    } else {
      over_.push_back(ns);
    }
  }
  void merge(const Histogram& o) {
    for (std::size_t i = 0; i < kBins; ++i) bins_[i] += o.bins_[i];
    over_.insert(over_.end(), o.over_.begin(), o.over_.end());
    n_ += o.n_;
    max_ = std::max(max_, o.max_);
  }
  std::uint64_t count() const { return n_; }
  double max_us() const { return static_cast<double>(max_) / 1e3; }
  /// The p-quantile in us (the middle of its 1 us bin).
  double quantile_us(double p) {
    if (n_ == 0) return 0.0;
    const auto rank = static_cast<std::uint64_t>(p * static_cast<double>(n_ - 1));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBins; ++i) {
      seen += bins_[i];
      if (seen > rank) return static_cast<double>(i) + 0.5;
    }
    std::sort(over_.begin(), over_.end());
    return static_cast<double>(over_[std::min<std::size_t>(rank - seen, over_.size() - 1)]) / 1e3;
  }

 private:
  static constexpr std::size_t kBins = 100000;
  std::vector<std::uint32_t> bins_ = std::vector<std::uint32_t>(kBins, 0);
  std::vector<std::int64_t> over_;
  std::uint64_t n_ = 0;
  std::int64_t max_ = 0;
};

/// When the runtime delivered each message, per topic and seq (written on the run thread,
/// read by the clients' threads).
struct Deliveries {
  std::vector<std::unique_ptr<std::atomic<std::int64_t>[]>> wall_ns;
  std::vector<std::uint64_t> capacity;
  std::vector<std::uint64_t> count;  ///< messages per topic (run thread; read after the run)
  std::uint64_t untracked = 0;       ///< seq beyond capacity: no latency for those
  Histogram lateness;

  explicit Deliveries(const std::vector<std::uint64_t>& cap) : wall_ns(cap.size()), capacity(cap), count(cap.size(), 0) {
    for (std::size_t t = 0; t < cap.size(); ++t) {
      if (cap[t] == 0) continue;
      wall_ns[t] = std::make_unique<std::atomic<std::int64_t>[]>(cap[t]);
      for (std::uint64_t i = 0; i < cap[t]; ++i) wall_ns[t][i].store(0, std::memory_order_relaxed);
    }
  }
};

struct TopicTally {
  std::uint64_t next_seq = 0;
  std::uint64_t received = 0;
  std::uint64_t out_of_order = 0;  ///< a seq at or below one already seen
};

/// One client; its handler runs on one of the client threads at a time (one read pending).
struct BenchClient {
  explicit BenchClient(net::io_context& ioc, std::size_t topics) : ws(ioc), tally(topics) {}
  websocket::stream<tcp::socket> ws;
  beast::flat_buffer buf;
  std::vector<TopicTally> tally;  ///< per topic; subscription id = topic index
  Histogram latency;
  std::atomic<std::uint64_t> frames{0};  ///< MessageData frames, all channels
  std::uint64_t unparsed = 0;            ///< MessageData without a readable seq or subscription
  std::string error;                     ///< why its reading ended (a protocol error, a close)
  std::int64_t error_ns = 0;             ///< when
};

std::uint64_t seq_of(std::string_view payload) {
  const auto at = payload.find("\"seq\":");
  if (at == std::string_view::npos) return ~0ull;
  std::uint64_t v = 0;
  const auto r = std::from_chars(payload.data() + at + 6, payload.data() + payload.size(), v);
  return r.ec == std::errc() ? v : ~0ull;
}

void read_loop(BenchClient& c, const Deliveries& del) {
  c.ws.async_read(c.buf, [&c, &del](beast::error_code ec, std::size_t) {
    if (ec) {
      c.error = ec.message();
      c.error_ns = now_ns();
      return;
    }
    const std::int64_t now = now_ns();
    const auto data = c.buf.data();
    const auto* b = static_cast<const unsigned char*>(data.data());
    if (c.ws.got_binary() && data.size() >= 13 && b[0] == 1) {  // MessageData
      c.frames.fetch_add(1, std::memory_order_relaxed);
      const std::uint32_t sub = b[1] | (b[2] << 8) | (b[3] << 16) | (static_cast<std::uint32_t>(b[4]) << 24);
      const std::uint64_t seq = seq_of({reinterpret_cast<const char*>(b) + 13, data.size() - 13});
      if (sub < c.tally.size() && seq != ~0ull) {
        TopicTally& t = c.tally[sub];
        if (seq >= t.next_seq) {
          ++t.received;
          t.next_seq = seq + 1;
        } else {
          ++t.out_of_order;
        }
        if (seq < del.capacity[sub]) {
          const std::int64_t at = del.wall_ns[sub][seq].load(std::memory_order_relaxed);
          if (at > 0) c.latency.add(now - at);
        }
      } else {
        ++c.unparsed;
      }
    }
    c.buf.consume(c.buf.size());
    read_loop(c, del);
  });
}

// ServerOptions::coalesce and ServerStats::socket_writes / bytes_sent came with issue 17; read
// through these, the benchmark also builds against the server before it (the "before" figures).
template <class Options>
void set_coalesce(Options& o, bool on) {
  if constexpr (requires { o.coalesce; }) o.coalesce = on;
}
template <class Stats>
std::uint64_t socket_writes(const Stats& s) {
  if constexpr (requires { s.socket_writes; }) {
    return s.socket_writes;
  } else {
    return 0;
  }
}
template <class Stats>
std::uint64_t bytes_sent(const Stats& s) {
  if constexpr (requires { s.bytes_sent; }) {
    return s.bytes_sent;
  } else {
    return 0;
  }
}

std::set<int> task_ids() {
  std::set<int> ids;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task")) ids.insert(std::stoi(e.path().filename()));
  return ids;
}

/// CPU time and run-queue wait of a thread of this process in ns (schedstat), 0 once it has ended.
std::pair<std::int64_t, std::int64_t> task_schedstat(int tid) {
  std::ifstream in(fmt::format("/proc/self/task/{}/schedstat", tid));
  std::int64_t cpu = 0, wait = 0;
  in >> cpu >> wait;
  return in ? std::pair{cpu, wait} : std::pair<std::int64_t, std::int64_t>{0, 0};
}

/// This thread's time waiting on a run queue (runnable, not running) in ns: schedstat's second field.
std::int64_t runqueue_wait_ns() {
  std::ifstream in("/proc/thread-self/schedstat");
  std::int64_t cpu = 0, wait = 0;
  in >> cpu >> wait;
  return in ? wait : 0;
}

std::pair<std::int64_t, std::int64_t> tasks_schedstat(const std::vector<int>& tids) {
  std::pair<std::int64_t, std::int64_t> sum{0, 0};
  for (int t : tids) {
    const auto [cpu, wait] = task_schedstat(t);
    sum.first += cpu;
    sum.second += wait;
  }
  return sum;
}

struct RunSpec {
  int clients = 0;
  bool all_channels = true;  ///< false: /rig/accel alone
  bool coalesce = true;
};

struct RunFigures {
  RunSpec spec;
  bool ok = true;
  std::string error;
  double received_min = 0, received_mean = 0;
  std::uint64_t published = 0, lost_max = 0, out_of_order = 0, unparsed = 0;
  int read_errors = 0;        ///< clients whose reading ended before the server was stopped
  std::string first_read_error;
  std::uint64_t delivered = 0;  ///< MessageData frames the clients received, all channels
  double lat_p50_us = 0, lat_p99_us = 0, lat_max_us = 0;
  std::uint64_t lat_n = 0, untracked = 0;
  double late_p99_ms = 0, late_max_ms = 0, run_late_mean_ms = 0, run_late_max_ms = 0;
  double server_cpu_ms = 0, server_ns_per_msg = 0;
  int server_threads = 0;
  double client_cpu_share = 0, pipeline_cpu_ms = 0, pipeline_runqueue_ms = 0, wall_s = 0;
  double server_runqueue_ms = 0, client_runqueue_ms = 0;  ///< summed over their threads
  tipcast::server::ServerStats stats;
  std::vector<std::uint64_t> topic_counts;
};

struct Bench {
  std::string pipeline;
  double seconds = 3.0;
  double warmup = 0.5;
  int client_threads = 1;
  std::vector<std::uint64_t> capacity;  ///< per topic, from the 0-client run
  std::string load_before, load_after;  ///< /proc/loadavg
};

void connect_client(BenchClient& c, const std::string& port, const tipcast::Graph& g, bool all_channels,
                    std::vector<bool>& image) {
  tcp::resolver resolver(c.ws.get_executor());
  net::connect(c.ws.next_layer(), resolver.resolve("127.0.0.1", port));
  c.ws.next_layer().set_option(tcp::no_delay(true));
  c.ws.set_option(websocket::stream_base::decorator([](websocket::request_type& req) {
    req.set(beast::http::field::sec_websocket_protocol, tipcast::server::kSubprotocol);
  }));
  c.ws.handshake("127.0.0.1", "/");
  json adv;
  while (adv.is_null()) {
    c.ws.read(c.buf);
    json j = json::parse(beast::buffers_to_string(c.buf.data()), nullptr, false);
    c.buf.consume(c.buf.size());
    if (j.is_object() && j.value("op", "") == "advertise") adv = j;
  }
  json subs = json::array();
  for (const json& ch : adv["channels"]) {
    const std::string name = ch["topic"].get<std::string>();
    const int topic = g.find_topic(std::string_view(name).substr(name.starts_with('/') ? 1 : 0));
    if (topic < 0) throw std::runtime_error("advertised channel " + name + " is no topic of the graph");
    const std::string schema = ch.value("schemaName", "");
    image[topic] = schema == "foxglove.CompressedImage" || schema == "tipcast.image";
    if (all_channels || name == "/rig/accel") subs.push_back({{"id", topic}, {"channelId", ch["id"]}});
  }
  if (subs.empty()) throw std::runtime_error("the server advertises no /rig/accel channel");
  c.ws.text(true);
  c.ws.write(net::buffer(json{{"op", "subscribe"}, {"subscriptions", subs}}.dump()));
  c.ws.write(net::buffer(json{{"op", "getParameters"}, {"id", "sync"}}.dump()));
  for (;;) {  // the subscriptions are in place once the reply to the later request arrives
    c.ws.read(c.buf);
    const bool text = c.ws.got_text();
    const json j = text ? json::parse(beast::buffers_to_string(c.buf.data()), nullptr, false) : json();
    c.buf.consume(c.buf.size());
    if (j.is_object() && j.value("op", "") == "parameterValues") break;
  }
}

RunFigures run_once(Bench& bench, const RunSpec& spec) {
  RunFigures f;
  f.spec = spec;
  auto loaded = tipcast::load_pipeline_graph(bench.pipeline, {});
  tipcast::RunOptions options;
  options.clock = tipcast::ClockMode::realtime;
  options.duration = tipcast::seconds_to_time(bench.warmup + bench.seconds);
  const tipcast::Time measured_from = tipcast::seconds_to_time(bench.warmup);
  options.realtime_speed = loaded.graph.realtime_speed;
  const double speed = options.realtime_speed;
  tipcast::Runtime runtime(std::move(loaded.graph), options);
  const tipcast::Graph& g = runtime.graph();
  const std::size_t topics = g.topics.size();
  if (bench.capacity.size() != topics) bench.capacity.assign(topics, 0);

  Deliveries del(bench.capacity);
  std::int64_t run_start_ns = 0;
  runtime.add_observer([&](int topic, const tipcast::Topic&, const tipcast::Message& m) {
    const std::int64_t now = now_ns();
    ++del.count[topic];
    const bool measured = m.t_avail >= measured_from;
    if (measured && topic != 0)
      del.lateness.add(now - run_start_ns - static_cast<std::int64_t>(static_cast<double>(m.t_avail) / speed));
    if (m.seq < del.capacity[topic]) {
      del.wall_ns[topic][m.seq].store(measured ? now : -1, std::memory_order_relaxed);
    } else if (spec.clients > 0) {
      ++del.untracked;
    }
  });

  tipcast::server::ServerOptions so;
  so.listen = "127.0.0.1:0";
  set_coalesce(so, spec.coalesce);
  const std::set<int> before = task_ids();
  auto server = tipcast::server::start_monitor(runtime, so);
  std::vector<int> server_tids;
  for (int t : task_ids())
    if (!before.contains(t)) server_tids.push_back(t);
  f.server_threads = static_cast<int>(server_tids.size());
  const std::string addr = server->address();
  const std::string port = addr.substr(addr.rfind(':') + 1);

  net::io_context ioc;
  std::vector<std::unique_ptr<BenchClient>> cs;
  std::vector<bool> image(topics, false);
  for (int i = 0; i < spec.clients; ++i) {
    auto c = std::make_unique<BenchClient>(ioc, topics);
    connect_client(*c, port, g, spec.all_channels, image);
    cs.push_back(std::move(c));
  }
  for (auto& c : cs) read_loop(*c, del);

  const auto [server_cpu0, server_wait0] = tasks_schedstat(server_tids);
  std::vector<std::int64_t> client_cpu(spec.clients > 0 ? bench.client_threads : 0, 0);
  std::vector<std::int64_t> client_wait(client_cpu.size(), 0);
  std::vector<std::thread> readers;
  for (std::size_t i = 0; i < client_cpu.size(); ++i) {
    readers.emplace_back([&ioc, &client_cpu, &client_wait, i] {
      const std::int64_t cpu0 = thread_cpu_ns(), wait0 = runqueue_wait_ns();
      ioc.run();
      client_cpu[i] = thread_cpu_ns() - cpu0;
      client_wait[i] = runqueue_wait_ns() - wait0;
    });
  }
  const std::int64_t pipeline_cpu0 = thread_cpu_ns();
  const std::int64_t pipeline_wait0 = runqueue_wait_ns();
  const std::int64_t wall0 = now_ns();
  run_start_ns = now_ns();  // the runtime's wall start is a few us later: lateness errs high by that
  const tipcast::RunResult r = runtime.run();
  f.pipeline_cpu_ms = static_cast<double>(thread_cpu_ns() - pipeline_cpu0) / 1e6;
  f.pipeline_runqueue_ms = static_cast<double>(runqueue_wait_ns() - pipeline_wait0) / 1e6;
  if (!r.ok) {
    f.ok = false;
    f.error = r.error;
  }
  // Drain: until no client has received a frame for 150 ms (at most 5 s).
  auto total_frames = [&] {
    std::uint64_t n = 0;
    for (auto& c : cs) n += c->frames.load(std::memory_order_relaxed);
    return n;
  };
  if (!cs.empty()) {
    std::uint64_t last = total_frames();
    int quiet = 0;
    for (int i = 0; i < 100 && quiet < 3; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const std::uint64_t n = total_frames();
      quiet = n == last ? quiet + 1 : 0;
      last = n;
    }
  }
  f.wall_s = static_cast<double>(now_ns() - wall0) / 1e9;
  f.stats = server->stats();
  const auto [server_cpu1, server_wait1] = tasks_schedstat(server_tids);
  f.server_cpu_ms = static_cast<double>(server_cpu1 - server_cpu0) / 1e6;
  f.server_runqueue_ms = static_cast<double>(server_wait1 - server_wait0) / 1e6;
  const std::int64_t stopping_ns = now_ns();
  server.reset();
  ioc.stop();
  for (auto& t : readers) t.join();

  f.topic_counts = del.count;
  f.run_late_mean_ms = r.mean_lateness_s * 1e3;
  f.run_late_max_ms = r.max_lateness_s * 1e3;
  f.late_p99_ms = del.lateness.quantile_us(0.99) / 1e3;
  f.late_max_ms = del.lateness.max_us() / 1e3;
  f.untracked = del.untracked;
  Histogram lat;
  f.received_min = cs.empty() ? 0.0 : 1.0;
  for (auto& c : cs) {
    std::uint64_t published = 0, got = 0;
    for (std::size_t t = 0; t < topics; ++t) {
      const bool subscribed = spec.all_channels || g.topics[t].name == "rig/accel";
      if (!subscribed || image[t]) continue;
      published += del.count[t];
      got += std::min(c->tally[t].received, del.count[t]);
      f.out_of_order += c->tally[t].out_of_order;
    }
    f.published = published;
    const double share = published ? static_cast<double>(got) / static_cast<double>(published) : 0.0;
    f.received_min = std::min(f.received_min, share);
    f.received_mean += share / static_cast<double>(cs.size());
    f.lost_max = std::max(f.lost_max, published - got);
    f.delivered += c->frames.load();
    f.unparsed += c->unparsed;
    if (!c->error.empty() && c->error_ns < stopping_ns) {
      if (f.read_errors++ == 0) f.first_read_error = c->error;
    }
    lat.merge(c->latency);
  }
  f.lat_n = lat.count();
  f.lat_p50_us = lat.quantile_us(0.5);
  f.lat_p99_us = lat.quantile_us(0.99);
  f.lat_max_us = lat.max_us();
  f.server_ns_per_msg = f.delivered ? f.server_cpu_ms * 1e6 / static_cast<double>(f.delivered) : 0.0;
  std::int64_t clients_cpu = 0;
  for (auto v : client_cpu) clients_cpu += v;
  for (auto v : client_wait) f.client_runqueue_ms += static_cast<double>(v) / 1e6;
  f.client_cpu_share = f.wall_s > 0 ? static_cast<double>(clients_cpu) / 1e9 / f.wall_s : 0.0;
  return f;
}

json to_json(const RunFigures& f, double ref_ns, double late_p99_ref_ms) {
  return {{"clients", f.spec.clients},
          {"channels", f.spec.clients == 0 ? "none" : (f.spec.all_channels ? "all" : "/rig/accel")},
          {"coalesce", f.spec.coalesce},
          {"ok", f.ok},
          {"error", f.error},
          {"received_min", f.received_min},
          {"received_mean", f.received_mean},
          {"published_per_client", f.published},
          {"lost_max", f.lost_max},
          {"out_of_order", f.out_of_order},
          {"unparsed", f.unparsed},
          {"read_errors", f.read_errors},
          {"first_read_error", f.first_read_error},
          {"delivered", f.delivered},
          {"latency_p50_us", f.lat_p50_us},
          {"latency_p99_us", f.lat_p99_us},
          {"latency_max_us", f.lat_max_us},
          {"latency_samples", f.lat_n},
          {"latency_untracked", f.untracked},
          {"lateness_p99_ms", f.late_p99_ms},
          {"lateness_max_ms", f.late_max_ms},
          {"lateness_p99_minus_no_clients_ms", f.late_p99_ms - late_p99_ref_ms},
          {"run_lateness_mean_ms", f.run_late_mean_ms},
          {"run_lateness_max_ms", f.run_late_max_ms},
          {"server_cpu_ms", f.server_cpu_ms},
          {"server_threads", f.server_threads},
          {"server_cpu_ns_per_message", f.server_ns_per_msg},
          {"server_cpu_per_message_over_reference", ref_ns > 0 ? f.server_ns_per_msg / ref_ns : 0.0},
          {"messages_per_socket_write",
           socket_writes(f.stats) ? static_cast<double>(f.stats.messages_sent) / static_cast<double>(socket_writes(f.stats))
                                  : 0.0},
          {"server_messages_sent", f.stats.messages_sent},
          {"server_socket_writes", socket_writes(f.stats)},
          {"server_bytes_sent", bytes_sent(f.stats)},
          {"server_client_drops", f.stats.client_drops},
          {"server_handover_drops", f.stats.handover_drops},
          {"client_cpu_share", f.client_cpu_share},
          {"pipeline_cpu_ms", f.pipeline_cpu_ms},
          {"pipeline_runqueue_wait_ms", f.pipeline_runqueue_ms},
          {"server_runqueue_wait_ms", f.server_runqueue_ms},
          {"client_runqueue_wait_ms", f.client_runqueue_ms},
          {"wall_s", f.wall_s}};
}

std::string row(const RunFigures& f, double ref_ns, double late_p99_ref_ms) {
  const std::string who = f.spec.clients == 0 ? "-" : (f.spec.all_channels ? "all" : "/rig/accel");
  if (f.spec.clients == 0) {
    return fmt::format("{:>7}  {:<10}  {:<8}  {:>8}  {:>21}  {:>6.2f} {:>7.2f}  {:>8}  {:>6.0f}  {:>8}  {:>6}  {:>9}  {:>8}  {:>6}",
                       0, who, "-", "-", "-", f.late_p99_ms, f.late_max_ms, "-", f.pipeline_runqueue_ms, "-", "-", "-",
                       "-", "-");
  }
  const std::string lat = fmt::format("{:.0f} / {:.0f} / {:.0f}", f.lat_p50_us, f.lat_p99_us, f.lat_max_us);
  const std::string per_write =
      socket_writes(f.stats)
          ? fmt::format("{:.1f}", static_cast<double>(f.stats.messages_sent) / static_cast<double>(socket_writes(f.stats)))
          : std::string("-");
  return fmt::format(
      "{:>7}  {:<10}  {:<8}  {:>7.2f}%  {:>21}  {:>6.2f} {:>7.2f}  {:>+8.2f}  {:>6.0f}  {:>8.0f}  {:>6.1f}  {:>9}  {:>8}  "
      "{:>5.0f}%{}",
      f.spec.clients, who, f.spec.coalesce ? "on" : "off", f.received_min * 100, lat, f.late_p99_ms, f.late_max_ms,
      f.late_p99_ms - late_p99_ref_ms, f.pipeline_runqueue_ms, f.server_ns_per_msg, ref_ns > 0 ? f.server_ns_per_msg / ref_ns : 0.0,
      per_write, f.stats.client_drops + f.stats.handover_drops, f.client_cpu_share * 100,
      (f.ok ? std::string() : "  run failed: " + f.error) +
          (f.read_errors ? fmt::format("  {} client(s) stopped reading: {}", f.read_errors, f.first_read_error)
                         : std::string()));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Fan-out of the monitoring server: loopback WebSocket clients subscribed to pipelines/default.yaml "
      "running in realtime in this process; received share, latency, pipeline lateness, server CPU per "
      "message, with coalescing on and off (issue 17)."};
  Bench bench;
  bench.pipeline = std::string(TIPCAST_SOURCE_DIR) + "/pipelines/default.yaml";
  bool quick = false;
  std::string json_file;
  std::string ignored_min_time;
  auto* seconds_opt = app.add_option("--seconds", bench.seconds, "realtime seconds measured per run (default 3)")
                          ->check(CLI::Range(0.2, 600.0));
  app.add_option("--warmup", bench.warmup,
                 "realtime seconds at the start of each run left out of latency and lateness (default 0.5)")
      ->check(CLI::Range(0.0, 60.0));
  app.add_flag("--quick", quick, "a CI-sized slice: 1 s measured per run, 1 and 5 clients on every channel only");
  app.add_option("--json", json_file, "also write the figures to this file as JSON");
  app.add_option("--client-threads", bench.client_threads, "threads running the clients' shared io_context (default 1)")
      ->check(CLI::Range(1, 16));
  app.add_option("--pipeline", bench.pipeline, "the pipeline file (default: the tree's pipelines/default.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--benchmark_min_time", ignored_min_time, "accepted and ignored (make bench passes it to every benchmark)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  if (quick && seconds_opt->count() == 0) bench.seconds = 1.0;

  setenv("TIPCAST_PLUGIN_PATH", TIPCAST_PLUGIN_DIR, 0);
  std::vector<RunSpec> specs;
  for (bool coalesce : {true, false}) {
    for (int n : quick ? std::vector<int>{1, 5} : std::vector<int>{1, 5, 20}) specs.push_back({n, true, coalesce});
    if (!quick) specs.push_back({20, false, coalesce});
  }

  try {
    auto loadavg = [] {
      std::ifstream in("/proc/loadavg");
      std::string one, five;
      in >> one >> five;
      return one + " " + five;
    };
    bench.load_before = loadavg();
    const double ref_before = tipcast::bench::kalman2_reference_ns();
    // The run without clients comes first: the lateness to compare with, and each topic's
    // message count, which sizes the delivery tables of the runs with clients.
    RunFigures none = run_once(bench, {0, true, true});
    for (std::size_t t = 0; t < none.topic_counts.size(); ++t)
      bench.capacity[t] = none.topic_counts[t] + none.topic_counts[t] / 2 + 1024;
    std::vector<RunFigures> runs;
    for (const RunSpec& s : specs) runs.push_back(run_once(bench, s));
    const double ref_after = tipcast::bench::kalman2_reference_ns();
    bench.load_after = loadavg();
    const double ref = (ref_before + ref_after) / 2;

    std::uint64_t per_s = 0;
    for (auto n : none.topic_counts) per_s += n;
    fmt::print("tipcast_bench_server: {} in realtime, {:.1f} s measured per run after {:.1f} s of warm-up, {} messages/s "
               "published over {} topics;\nclients on one io_context run by {} thread(s); {} hardware threads, load "
               "average (1, 5 min) {} before, {} after\n",
               std::filesystem::path(bench.pipeline).filename().string(), bench.seconds, bench.warmup,
               static_cast<std::uint64_t>(static_cast<double>(per_s) / (bench.warmup + bench.seconds)),
               none.topic_counts.size(), bench.client_threads, std::thread::hardware_concurrency(), bench.load_before,
               bench.load_after);
    fmt::print("reference: Eigen 2-state Kalman predict+update {:.1f} ns of CPU (before the runs {:.1f}, after {:.1f})\n\n", ref,
               ref_before, ref_after);
    fmt::print("{:>7}  {:<10}  {:<8}  {:>8}  {:>21}  {:>14}  {:>8}  {:>6}  {:>8}  {:>6}  {:>9}  {:>8}  {:>6}\n",
               "clients", "channels", "coalesce", "received", "latency p50/p99/max", "lateness p99/max", "d p99", "runq",
               "srv ns", "x ref", "msg/write", "drops", "client");
    fmt::print("{:>7}  {:<10}  {:<8}  {:>8}  {:>21}  {:>14}  {:>8}  {:>6}  {:>8}  {:>6}  {:>9}  {:>8}  {:>6}\n", "", "", "",
               "min", "us", "ms", "ms", "ms", "/msg", "", "", "", "cpu");
    fmt::print("{}\n", row(none, ref, none.late_p99_ms));
    for (const auto& f : runs) fmt::print("{}\n", row(f, ref, none.late_p99_ms));
    fmt::print(
        "\nreceived: min over clients of messages received / published, non-image channels (per-topic seq); latency: "
        "runtime's delivery to the client's read handler;\nlateness: the pipeline's delivery after t_avail's wall time, "
        "d p99 = minus the run without clients;\nrunq: the pipeline thread's time runnable but not running (CPU starvation); srv ns/msg: server threads' CPU per delivered message (x ref: over the\n"
        "reference); msg/write: ServerStats messages_sent / socket_writes ('-': not counted); drops: client + hand-over "
        "drops; client cpu: the client threads' CPU over one core.\n");

    bool ok = none.ok;
    for (const auto& f : runs) ok = ok && f.ok;
    if (!json_file.empty()) {
      json out = {{"pipeline", bench.pipeline},
                  {"seconds", bench.seconds},
                  {"warmup_s", bench.warmup},
                  {"loadavg_before", bench.load_before},
                  {"loadavg_after", bench.load_after},
                  {"client_threads", bench.client_threads},
                  {"hardware_threads", std::thread::hardware_concurrency()},
                  {"reference_ns", ref},
                  {"reference_ns_before", ref_before},
                  {"reference_ns_after", ref_after},
                  {"runs", json::array()}};
      out["runs"].push_back(to_json(none, ref, none.late_p99_ms));
      for (const auto& f : runs) out["runs"].push_back(to_json(f, ref, none.late_p99_ms));
      std::ofstream file(json_file);
      file << out.dump(2) << "\n";
      if (!file) {
        fmt::print(stderr, "tipcast_bench_server: cannot write {}\n", json_file);
        return 1;
      }
    }
    if (!ok) {
      fmt::print(stderr, "tipcast_bench_server: a run failed (see the table)\n");
      return 1;
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "tipcast_bench_server: {}\n", e.what());
    return 1;
  }
  return 0;
}
