// Fan-out of the monitoring server: N WebSocket clients on loopback subscribe to the
// simulated rig's 11 kHz accelerometer topic and a 1 kHz prediction-rate topic while the
// pipeline runs on the realtime clock for 3 s.
//
//   rig.mflm --> rig/accel (vector3, 11 kHz)                      -> server -> N clients
//            --> rig/voltage (1 kHz) --> basic.delay (retimed by the horizon) -> predictor/out
//
// (basic.delay stands in for the predictor until the predictor nodes exist: the server
// sees the same 1 kHz rate of small JSON messages.)
//
// Latency is the wall time from the message's delivery in the pipeline (seen by an
// observer registered before the server's) to its receipt by a client, over every message
// every client received: p50_us, p99_us, max_us. lateness_mean_ms / lateness_max_ms are the
// pipeline's realtime lateness (RunResult), to compare with 0 clients. received is the
// fraction of the messages published that each client got on average; drops the server's
// count. Goal: p99 <= 2 ms with 20 clients, and no lateness added.
#include <algorithm>
#include <charconv>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include <benchmark/benchmark.h>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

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

constexpr double kDuration = 3.0;

std::string write_pipeline() {
  const auto path = std::filesystem::temp_directory_path() / "tipcast_bench_fanout.yaml";
  std::ofstream out(path);
  out << "name: fanout\nclock: realtime\nduration: " << kDuration << "\nnodes:\n"
      << "  rig: {kind: rig.mflm}\n"
      << "  predictor: {kind: basic.delay, params: {delay: 0.15, retime: true}, inputs: {in: rig/voltage}}\n";
  return path.string();
}

/// Publication times per topic, indexed by the message's sequence number.
struct PublishTimes {
  std::vector<std::vector<std::int64_t>> ns;  // topic -> seq -> steady ns
  std::vector<bool> watched;
};

/// One client reading on the shared io_context.
struct BenchClient {
  explicit BenchClient(net::io_context& ioc) : ws(ioc) {}
  websocket::stream<tcp::socket> ws;
  beast::flat_buffer buf;
  std::map<std::uint32_t, int> sub_topic;
  std::vector<std::int64_t> latencies_ns;
  std::uint64_t received = 0;
};

std::uint64_t seq_of(std::string_view payload) {
  const auto at = payload.find("\"seq\":");
  if (at == std::string_view::npos) return ~0ull;
  std::uint64_t v = 0;
  std::from_chars(payload.data() + at + 6, payload.data() + payload.size(), v);
  return v;
}

void read_loop(BenchClient& c, const PublishTimes& pub) {
  c.ws.async_read(c.buf, [&c, &pub](beast::error_code ec, std::size_t) {
    if (ec) return;
    const auto now = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
    if (c.ws.got_binary() && c.buf.size() > 13) {
      const auto data = c.buf.data();
      const auto* b = static_cast<const unsigned char*>(data.data());
      const std::uint32_t sub = b[1] | (b[2] << 8) | (b[3] << 16) | (static_cast<std::uint32_t>(b[4]) << 24);
      const auto it = c.sub_topic.find(sub);
      const std::uint64_t seq = seq_of({reinterpret_cast<const char*>(b) + 13, data.size() - 13});
      if (it != c.sub_topic.end() && seq < pub.ns[it->second].size() && pub.ns[it->second][seq] > 0) {
        c.latencies_ns.push_back(now - pub.ns[it->second][seq]);
        ++c.received;
      }
    }
    c.buf.consume(c.buf.size());
    read_loop(c, pub);
  });
}

void BM_FanOut(benchmark::State& state) {
  const int clients = static_cast<int>(state.range(0));
  setenv("TIPCAST_PLUGIN_PATH", TIPCAST_PLUGIN_DIR, 1);
  const std::string file = write_pipeline();
  std::vector<std::int64_t> all;
  double late_mean = 0, late_max = 0, received_fraction = 0;
  std::uint64_t drops = 0;
  for (auto _ : state) {
    auto loaded = tipcast::load_pipeline_graph(file, {});
    tipcast::RunOptions options;
    options.clock = tipcast::ClockMode::realtime;
    options.duration = tipcast::seconds_to_time(kDuration);
    tipcast::Runtime runtime(std::move(loaded.graph), options);
    const auto& g = runtime.graph();
    const int accel = g.find_topic("rig/accel"), pred = g.find_topic("predictor/out");
    PublishTimes pub;
    pub.ns.resize(g.topics.size());
    pub.watched.assign(g.topics.size(), false);
    pub.watched[accel] = pub.watched[pred] = true;
    pub.ns[accel].assign(static_cast<std::size_t>(kDuration * 11000 * 1.1) + 100, 0);
    pub.ns[pred].assign(static_cast<std::size_t>(kDuration * 1000 * 1.1) + 100, 0);
    std::uint64_t published = 0;
    runtime.add_observer([&](int topic, const tipcast::Topic&, const tipcast::Message& m) {
      if (!pub.watched[topic] || m.seq >= pub.ns[topic].size()) return;
      pub.ns[topic][m.seq] =
          std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
      ++published;
    });
    tipcast::server::ServerOptions so;
    so.listen = "127.0.0.1:0";
    auto server = tipcast::server::start_monitor(runtime, so);
    const std::string addr = server->address();
    const std::string port = addr.substr(addr.rfind(':') + 1);

    net::io_context ioc;
    std::vector<std::unique_ptr<BenchClient>> cs;
    for (int i = 0; i < clients; ++i) {
      auto c = std::make_unique<BenchClient>(ioc);
      tcp::resolver resolver(ioc);
      net::connect(c->ws.next_layer(), resolver.resolve("127.0.0.1", port));
      c->ws.next_layer().set_option(tcp::no_delay(true));
      c->ws.set_option(websocket::stream_base::decorator([](websocket::request_type& req) {
        req.set(beast::http::field::sec_websocket_protocol, tipcast::server::kSubprotocol);
      }));
      c->ws.handshake("127.0.0.1", "/");
      json adv;
      while (adv.is_null()) {
        c->ws.read(c->buf);
        json j = json::parse(beast::buffers_to_string(c->buf.data()));
        c->buf.consume(c->buf.size());
        if (j["op"] == "advertise") adv = j;
      }
      json subs = json::array();
      for (const json& ch : adv["channels"]) {
        const int topic = static_cast<int>(ch["id"].get<std::uint32_t>()) - 1;
        if (topic == accel || topic == pred) {
          subs.push_back({{"id", ch["id"]}, {"channelId", ch["id"]}});
          c->sub_topic[ch["id"].get<std::uint32_t>()] = topic;
        }
      }
      c->ws.text(true);
      c->ws.write(net::buffer(json{{"op", "subscribe"}, {"subscriptions", subs}}.dump()));
      c->ws.write(net::buffer(json{{"op", "getParameters"}, {"id", "sync"}}.dump()));
      for (;;) {  // the subscription is in place once the reply to the later request arrives
        c->ws.read(c->buf);
        const bool text = c->ws.got_text();
        const std::string s = beast::buffers_to_string(c->buf.data());
        c->buf.consume(c->buf.size());
        if (text && json::parse(s)["op"] == "parameterValues") break;
      }
      c->latencies_ns.reserve(static_cast<std::size_t>(kDuration * 12000));
      read_loop(*c, pub);
      cs.push_back(std::move(c));
    }
    std::thread reader([&] { ioc.run(); });
    const tipcast::RunResult r = runtime.run();
    // Let the last messages arrive, then stop the clients and the server.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    drops += server->stats().client_drops + server->stats().handover_drops;
    server.reset();
    ioc.stop();
    reader.join();
    late_mean = r.mean_lateness_s;
    late_max = std::max(late_max, r.max_lateness_s);
    std::uint64_t got = 0;
    for (auto& c : cs) {
      all.insert(all.end(), c->latencies_ns.begin(), c->latencies_ns.end());
      got += c->received;
    }
    received_fraction = clients ? static_cast<double>(got) / clients / std::max<std::uint64_t>(published, 1) : 0.0;
  }
  std::sort(all.begin(), all.end());
  auto q = [&](double p) {
    return all.empty() ? 0.0 : static_cast<double>(all[static_cast<std::size_t>(p * (all.size() - 1))]) / 1e3;
  };
  state.counters["p50_us"] = q(0.5);
  state.counters["p99_us"] = q(0.99);
  state.counters["max_us"] = all.empty() ? 0.0 : static_cast<double>(all.back()) / 1e3;
  state.counters["lateness_mean_ms"] = late_mean * 1e3;
  state.counters["lateness_max_ms"] = late_max * 1e3;
  state.counters["received"] = received_fraction;
  state.counters["drops"] = static_cast<double>(drops);
}
BENCHMARK(BM_FanOut)->Arg(0)->Arg(1)->Arg(20)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
