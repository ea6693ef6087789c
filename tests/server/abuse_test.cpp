// Abuse of the monitoring server over loopback (issue 9, "Server abuse"): malformed frames,
// a 16 MiB frame, more connections than the limit, slowloris requests, a client that
// subscribes to everything and never reads, writes without or with a wrong token, and a
// setParameters flood. Each test runs a realtime pipeline in-process with a legitimate
// client reading a 100 Hz topic, and passes when:
//
//   - the server still answers /healthz, within 2 s;
//   - the process's resident memory grew by at most kRssBound (/proc/self/statm, measured
//     after the abuse ended; the test's own buffers are freed first);
//   - the pipeline's mean realtime lateness during the abuse is at most kLatenessSlack
//     above its mean in the second before it;
//   - the legitimate client received at least half the messages of the abuse's span and
//     was never without one for more than 1 s;
//   - no write without the right token changed a parameter.
//
// Counts and durations are fixed; nothing is random but the malformed frames, which come
// from a fixed seed. The whole file runs in about 30 s.
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "served.hpp"
#include "test_support.hpp"

namespace {

using namespace server_test;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kRssBound = 48u << 20;  // bytes of resident memory the abuse may add
constexpr double kLatenessSlack = 0.010;       // s of mean lateness the abuse may add

// A 100 Hz constant for the legitimate client, and a 20 kHz sine for the flood of data.
constexpr const char* kAbusePipeline = R"(
name: abuse_test
clock: realtime
duration: 600
nodes:
  src: {kind: basic.signal, params: {shape: constant, amplitude: 1.0, offset: 0.0, rate: 100}}
  gain: {kind: basic.gain, params: {gain: 1.0}, inputs: {in: src/out}}
  fast: {kind: basic.signal, params: {shape: sine, frequency: 3.0, rate: 20000}}
)";

std::size_t rss_bytes() {
  std::ifstream f("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

/// Mean realtime lateness between two snapshots of the runtime's running mean.
double window_mean(const tipcast::LatenessStats& a, const tipcast::LatenessStats& b) {
  if (b.n <= a.n) return 0.0;
  return (b.mean_s * static_cast<double>(b.n) - a.mean_s * static_cast<double>(a.n)) / static_cast<double>(b.n - a.n);
}

/// A client that subscribes to /gain/out and reads it on its own thread, noting the
/// longest wait between two data frames.
class Watcher {
 public:
  explicit Watcher(unsigned short port) : client_(port) {
    const std::uint32_t ch = client_.channel(client_.handshake_messages(), "/gain/out");
    client_.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", ch}}}}});
    client_.read_binary();
    thread_ = std::thread([this] {
      auto last = Clock::now();
      beast::error_code ec;
      while (!stop_.load()) {
        beast::flat_buffer buf;
        client_.ws().read(buf, ec);
        if (ec) {
          failed_ = true;
          return;
        }
        if (!client_.ws().got_binary()) continue;
        const auto now = Clock::now();
        if (counting_.load()) {
          received_.fetch_add(1);
          const double gap = std::chrono::duration<double>(now - last).count();
          if (gap > max_gap_s_.load()) max_gap_s_.store(gap);
        }
        last = now;
      }
    });
  }
  ~Watcher() { stop(); }

  /// Starts counting (at the start of the abuse).
  void begin() {
    received_ = 0;
    max_gap_s_ = 0;
    counting_ = true;
    begun_ = Clock::now();
  }
  /// Stops counting and checks what it saw: at least half of 100 Hz over the span.
  void expect_served(const char* what) {
    counting_ = false;
    const double span = std::chrono::duration<double>(Clock::now() - begun_).count();
    EXPECT_FALSE(failed_.load()) << what << ": the legitimate client lost its connection";
    // The rate is a Release figure (see check()): under the sanitizers the client must still
    // be served without a 1 s gap, and its rate is printed.
    if (!tipcast_test::kSanitized) {
      EXPECT_GE(static_cast<double>(received_.load()), 0.5 * 100 * span) << what << ": over " << span << " s";
    }
    EXPECT_LT(max_gap_s_.load(), 1.0) << what << ": the legitimate client waited that long for a message";
    std::printf("[%s] legitimate client: %llu messages in %.2f s, longest gap %.3f s\n", what,
                static_cast<unsigned long long>(received_.load()), span, max_gap_s_.load());
  }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  Client client_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, counting_{false}, failed_{false};
  std::atomic<std::uint64_t> received_{0};
  std::atomic<double> max_gap_s_{0};
  Clock::time_point begun_;
};

/// The pass criteria around one abuse: baseline before, checks after.
class Abuse {
 public:
  Abuse(Served& s, Watcher& w, const char* what) : s_(s), w_(w), what_(what) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    base_a_ = s_.runtime().lateness();
    std::this_thread::sleep_for(std::chrono::seconds(1));
    base_b_ = s_.runtime().lateness();
    rss_before_ = rss_bytes();
    w_.begin();
  }
  /// Call when the abuse is over (and the test's own big buffers are freed).
  void check() {
    const auto during = s_.runtime().lateness();
    const double base = window_mean(base_a_, base_b_), abused = window_mean(base_b_, during);
    const auto t0 = Clock::now();
    const auto health = http_get(s_.port(), "/healthz");
    const double health_s = std::chrono::duration<double>(Clock::now() - t0).count();
    EXPECT_EQ(health.body(), "ok\n") << what_;
    EXPECT_LT(health_s, 2.0) << what_;
    const std::size_t rss_after = rss_bytes();
    const long long grown = static_cast<long long>(rss_after) - static_cast<long long>(rss_before_);
    // Both bounds are Release figures: under ASan the freed-memory quarantine (256 MiB) and
    // under TSan the shadow memory grow the resident set, and either slows the pipeline
    // several-fold. There the abuse still runs, for the sanitizers' sake, and the figures
    // are printed below.
    if (!tipcast_test::kSanitized) {
      EXPECT_LE(grown, static_cast<long long>(kRssBound)) << what_ << ": resident memory grew that much";
      EXPECT_LE(abused, base + kLatenessSlack) << what_ << ": mean lateness before " << base << " s, during " << abused;
    }
    EXPECT_TRUE(s_.runtime().running()) << what_;
    w_.expect_served(what_);
    const auto st = s_.server().stats();
    std::printf("[%s] rss %+.1f MiB (%.1f MiB); lateness mean %.3f ms before, %.3f ms during (max so far %.1f ms); "
                "/healthz in %.1f ms; server: %zu clients, %llu refused, %llu sent, %llu client drops\n",
                what_, static_cast<double>(grown) / (1 << 20), static_cast<double>(rss_after) / (1 << 20), base * 1e3,
                abused * 1e3, during.max_s * 1e3, health_s * 1e3, st.clients,
                static_cast<unsigned long long>(st.clients_refused), static_cast<unsigned long long>(st.messages_sent),
                static_cast<unsigned long long>(st.client_drops));
  }

 private:
  Served& s_;
  Watcher& w_;
  const char* what_;
  tipcast::LatenessStats base_a_, base_b_;
  std::size_t rss_before_ = 0;
};

ServerOptions abuse_options() {
  ServerOptions o = Served::make_options();
  o.request_timeout_s = 2.0;
  return o;
}

/// A raw TCP connection to the server, with 5 s read and write timeouts.
struct Raw {
  explicit Raw(unsigned short port) : socket(ioc) {
    socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    set_timeout(socket, 5);
  }
  bool write(std::string_view text) {
    beast::error_code ec;
    net::write(socket, net::buffer(text.data(), text.size()), ec);
    return !ec;
  }
  /// Reads until the server closes or `limit` s pass; true when it closed.
  bool closed_within(double limit) {
    const auto end = Clock::now() + std::chrono::duration<double>(limit);
    std::array<char, 4096> buf{};
    while (Clock::now() < end) {
      beast::error_code ec;
      socket.read_some(net::buffer(buf), ec);
      if (ec == net::error::eof || ec == net::error::connection_reset) return true;
      if (ec && ec != net::error::would_block && ec != net::error::try_again) return true;
    }
    return false;
  }
  /// The status line's code of the first response, 0 when none came.
  int status() {
    beast::flat_buffer buf;
    http::response<http::string_body> res;
    beast::error_code ec;
    http::read(socket, buf, res, ec);
    return ec ? 0 : static_cast<int>(res.result_int());
  }
  net::io_context ioc;
  tcp::socket socket;
};

/// 1000 malformed messages that each deserve a status: 500 text frames of broken or
/// ill-typed JSON and 500 binary frames of random bytes, from a fixed seed.
std::vector<std::pair<bool, std::string>> malformed_frames() {
  std::mt19937_64 gen(9);
  const std::vector<std::string> texts = {
      "", "{", "}", "{\"op\":", "null", "[]", "42", "\"subscribe\"", "{\"op\":5}", "{\"op\":null}", "{\"op\":[\"subscribe\"]}",
      "{\"op\":\"subscribe\"}", "{\"op\":\"subscribe\",\"subscriptions\":{}}",
      "{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":-1,\"channelId\":1e300}]}",
      "{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":1.5,\"channelId\":\"1\"}]}",
      "{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":4294967296,\"channelId\":1}]}",
      "{\"op\":\"subscribe\",\"subscriptions\":[7]}", "{\"op\":\"unsubscribe\",\"subscriptionIds\":[\"a\",-3,1e9]}",
      "{\"op\":\"getParameters\",\"parameterNames\":[1,2,3]}", "{\"op\":\"getParameters\",\"parameterNames\":\"/gain/gain\"}",
      "{\"op\":\"setParameters\"}", "{\"op\":\"setParameters\",\"parameters\":[{\"name\":\"/gain/gain\",\"value\":1e308}]}",
      "{\"op\":\"subscribeParameterUpdates\",\"parameterNames\":[{}]}", "{\"op\":\"\\u0000\"}",
      "{\"op\":\"subscribe\",\"op\":\"nonsense\"}", "{\"op\":\"fetchAsset\",\"uri\":\"file:///etc/passwd\"}",
      "{\"op\":\"getParameters\"," + std::string(3000, ' '), "\xef\xbb\xbf{\"op\":1}", "{\"op\":\"x\"}garbage",
      std::string(20000, '[') + std::string(20000, ']'),  // deep nesting
      "{\"a\":" + std::string(10000, '[') + "}",
  };
  std::vector<std::pair<bool, std::string>> out;
  for (int i = 0; i < 1000; ++i) {
    if (i % 2 == 0) {
      std::string t = texts[gen() % texts.size()];
      if (gen() % 3 == 0) {  // or printable junk
        t.clear();
        const std::size_t n = 1 + gen() % 2000;
        for (std::size_t k = 0; k < n; ++k) t += static_cast<char>(' ' + gen() % 95);
        if (!t.empty() && t[0] == '{') t[0] = '(';
      }
      out.emplace_back(false, t);
    } else {
      std::string b(gen() % 4097, '\0');
      for (char& c : b) c = static_cast<char>(gen() & 0xff);
      if (!b.empty() && gen() % 2) b[0] = static_cast<char>(1 + gen() % 4);  // look like client ops
      out.emplace_back(true, b);
    }
  }
  return out;
}

TEST(ServerAbuse, AThousandMalformedFramesEachGetAStatus) {
  Served s(abuse_options(), kAbusePipeline);
  Watcher w(s.port());
  Abuse abuse(s, w, "1000 malformed frames");
  Client bad(s.port());
  bad.handshake_messages();
  const auto frames = malformed_frames();
  int sent = 0, statuses = 0;
  for (const auto& [binary, data] : frames) {
    bad.send_raw(data, binary);
    ++sent;
    // Read the replies as they come, a frame at a time, so the server never closes this
    // client for not reading (that is another test).
    if (sent % 50 == 0) {
      bad.send({{"op", "getParameters"}, {"parameterNames", {"/gain/gain"}}, {"id", std::to_string(sent)}});
      for (;;) {
        const json j = bad.read_json();
        if (j["op"] == "status" && j["level"] == 2) ++statuses;
        if (j["op"] == "parameterValues" && j.value("id", "") == std::to_string(sent)) break;
      }
    }
  }
  EXPECT_EQ(sent, 1000);
  EXPECT_GE(statuses, 1000) << "every malformed frame gets at least one level-2 status";
  // Then frames the WebSocket layer itself refuses, each on a connection of its own: text
  // that is not UTF-8, a reserved opcode, an unmasked frame, a close with a bad code.
  const std::vector<std::string> broken = {
      std::string("\x81\x84\x00\x00\x00\x00\xff\xfe\xfd\xfc", 10),  // masked text, invalid UTF-8
      std::string("\x83\x80\x00\x00\x00\x00", 6),                   // opcode 3 (reserved)
      std::string("\x81\x05hello", 7),                              // not masked
      std::string("\x88\x82\x00\x00\x00\x00\x03\xe7", 8),           // close code 999
      std::string("\xc1\x80\x00\x00\x00\x00", 6),                   // RSV1 without an extension
      std::string("\x01\x80\x00\x00\x00\x00\x81\x80\x00\x00\x00\x00", 12),  // new message inside a fragmented one
  };
  for (const auto& bytes : broken) {
    Client c(s.port());
    c.handshake_messages();
    net::write(c.ws().next_layer(), net::buffer(bytes));
    beast::error_code ec;
    beast::flat_buffer buf;
    for (int i = 0; i < 100 && !ec; ++i) c.ws().read(buf, ec);
    EXPECT_TRUE(ec) << "the server keeps a connection that sent a broken frame";
  }
  abuse.check();
  EXPECT_EQ(std::get<double>(s.runtime().parameters("gain").at("gain")), 1.0);
}

TEST(ServerAbuse, ASixteenMebibyteFrameClosesOnlyItsConnection) {
  Served s(abuse_options(), kAbusePipeline);
  Watcher w(s.port());
  Abuse abuse(s, w, "16 MiB frames");
  for (const bool binary : {false, true}) {
    Client big(s.port());
    big.handshake_messages();
    {
      std::string huge(16u << 20, 'x');
      huge.replace(0, 9, "{\"op\":\"x\"");
      beast::error_code ec;
      big.ws().binary(binary);
      big.ws().write(net::buffer(huge), ec);  // may fail half-way: the server stops reading
    }
    beast::error_code ec;
    beast::flat_buffer buf;
    for (int i = 0; i < 1000 && !ec; ++i) big.ws().read(buf, ec);
    ASSERT_TRUE(ec);
    EXPECT_NE(ec, net::error::would_block) << "the read timed out instead of the server closing";
    if (ec == websocket::error::closed) {
      EXPECT_EQ(big.ws().reason().code, websocket::close_code::too_big);
    }
  }
  // A frame header announcing 16 MiB, then silence: closed by the limit, without the
  // server waiting for (or reserving) the payload.
  {
    Client liar(s.port());
    liar.handshake_messages();
    const std::string header("\x81\xff\x00\x00\x00\x00\x01\x00\x00\x00\x00\x00\x00\x00", 14);  // 127: 64-bit length 2^24
    net::write(liar.ws().next_layer(), net::buffer(header));
    beast::error_code ec;
    beast::flat_buffer buf;
    for (int i = 0; i < 100 && !ec; ++i) liar.ws().read(buf, ec);
    EXPECT_TRUE(ec);
    EXPECT_NE(ec, net::error::would_block);
  }
  // And an HTTP request with a 16 MiB body.
  {
    Raw r(s.port());
    r.write("POST /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: 16777216\r\n\r\n");
    const std::string chunk(1 << 16, 'y');
    for (int i = 0; i < 256 && r.write(chunk); ++i) {
    }
    EXPECT_EQ(r.status(), 413);
  }
  abuse.check();
}

TEST(ServerAbuse, TwoHundredConnectionsAtOnceGetTheLimitAndNoMore) {
  ServerOptions o = abuse_options();
  o.max_clients = 32;
  Served s(o, kAbusePipeline);
  Watcher w(s.port());  // holds one of the 32
  Abuse abuse(s, w, "200 connections at once");
  const std::string upgrade =
      "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: Upgrade\r\nUpgrade: websocket\r\n"
      "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
      "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";
  std::vector<std::unique_ptr<Raw>> conns;
  for (int i = 0; i < 200; ++i) conns.push_back(std::make_unique<Raw>(s.port()));
  for (auto& c : conns) c->write(upgrade);
  int accepted = 0, refused = 0, other = 0;
  for (auto& c : conns) {
    const int code = c->status();
    if (code == 101) {
      ++accepted;
    } else if (code == 503) {
      ++refused;
    } else {
      ++other;  // lost a race for the last slot: closed without an answer
    }
  }
  std::printf("200 upgrades: %d accepted, %d refused with 503, %d closed\n", accepted, refused, other);
  EXPECT_EQ(accepted, 31) << "the watcher holds the 32nd slot";
  EXPECT_EQ(accepted + refused + other, 200);
  EXPECT_EQ(s.server().stats().clients, 32u);
  // HTTP still works while the WebSocket slots are full.
  EXPECT_EQ(http_get(s.port(), "/healthz").body(), "ok\n");
  conns.clear();
  // Slots come back when the connections go.
  const auto give_up = Clock::now() + std::chrono::seconds(5);
  while (s.server().stats().clients > 1 && Clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(s.server().stats().clients, 1u);
  Client again(s.port());
  EXPECT_FALSE(again.ec) << again.ec.message();
  abuse.check();
}

TEST(ServerAbuse, SlowlorisRequestsAreCutOffAtTheRequestTimeout) {
  Served s(abuse_options(), kAbusePipeline);  // request_timeout 2 s
  Watcher w(s.port());
  Abuse abuse(s, w, "slowloris");
  // 60 connections: 20 send half a request line, 20 trickle one header byte every 100 ms
  // (forever, if the server let them), 20 send nothing at all.
  // The deadline runs from each accept, so the clock starts before the first connect.
  const auto start = Clock::now();
  std::vector<std::unique_ptr<Raw>> conns;
  for (int i = 0; i < 60; ++i) conns.push_back(std::make_unique<Raw>(s.port()));
  for (int i = 0; i < 20; ++i) conns[i]->write("GET /heal");
  for (int i = 20; i < 40; ++i) conns[i]->write("GET /healthz HTTP/1.1\r\nHost: x\r\n");
  std::vector<double> closed_at(60, -1);
  const std::string trickle = "X-Slow: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa";
  std::size_t pos = 0;
  while (Clock::now() - start < std::chrono::seconds(5)) {
    for (int i = 20; i < 40; ++i) {
      if (closed_at[i] < 0 && !conns[i]->write(std::string_view(&trickle[pos % trickle.size()], 1))) {
        closed_at[i] = std::chrono::duration<double>(Clock::now() - start).count();
      }
    }
    ++pos;
    // The server answers others meanwhile.
    if (pos % 10 == 0) {
      EXPECT_EQ(http_get(s.port(), "/healthz").body(), "ok\n");
    }
    for (int i = 0; i < 60; ++i) {
      if (closed_at[i] >= 0) continue;
      // A non-blocking peek: has the server closed it?
      char c;
      const ssize_t n = ::recv(conns[i]->socket.native_handle(), &c, 1, MSG_DONTWAIT | MSG_PEEK);
      if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)) {
        closed_at[i] = std::chrono::duration<double>(Clock::now() - start).count();
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  double latest = 0;
  for (int i = 0; i < 60; ++i) {
    EXPECT_GE(closed_at[i], 0) << "connection " << i << " still open after 5 s";
    EXPECT_GE(closed_at[i], 1.5) << "connection " << i << " closed before the timeout";
    latest = std::max(latest, closed_at[i]);
  }
  std::printf("slowloris: 60 partial requests, the last closed %.2f s after it began (request_timeout 2 s)\n", latest);
  conns.clear();
  abuse.check();
}

TEST(ServerAbuse, ConnectionsPastTheLimitAreRefusedAtOnce) {
  ServerOptions o = abuse_options();  // request_timeout 2 s
  o.max_connections = 8;
  Served s(o, kAbusePipeline);
  Watcher w(s.port());  // a WebSocket client: not an HTTP connection any more
  Abuse abuse(s, w, "connections past the limit");
  std::vector<std::unique_ptr<Raw>> idle;
  for (int i = 0; i < 8; ++i) idle.push_back(std::make_unique<Raw>(s.port()));
  // The 8 are accepted (and idle) once a request sent after them is refused.
  const auto give_up = Clock::now() + std::chrono::seconds(1);
  while (s.server().stats().connections_refused == 0 && Clock::now() < give_up) {
    Raw probe(s.port());
    if (probe.status() == 503) break;
  }
  const auto refused_before = s.server().stats().connections_refused;
  ASSERT_GE(refused_before, 1u);
  // For 1 s (half the request timeout, so the 8 stay open), one connection after another.
  const auto start = Clock::now();
  int attempts = 0, refused = 0;
  double slowest = 0;
  while (Clock::now() - start < std::chrono::seconds(1)) {
    const auto t0 = Clock::now();
    Raw extra(s.port());
    refused += extra.status() == 503;
    ++attempts;
    slowest = std::max(slowest, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::printf("%d connections past 8 idle ones in 1 s: %d answered 503, the slowest in %.1f ms\n", attempts, refused,
              slowest * 1e3);
  EXPECT_GE(attempts, 100);
  EXPECT_EQ(refused, attempts);
  EXPECT_EQ(s.server().stats().connections_refused, refused_before + static_cast<std::uint64_t>(attempts));
  EXPECT_LT(slowest, 0.5) << "a refusal must not wait for the request timeout";
  // The WebSocket client kept its stream meanwhile; once the idle ones go, HTTP is served again.
  idle.clear();
  const auto again = Clock::now() + std::chrono::seconds(2);
  int status = 0;
  while (Clock::now() < again && (status = http_get(s.port(), "/healthz").result_int()) != 200) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(status, 200);
  abuse.check();
}

TEST(ServerAbuse, AClientSubscribedToEverythingThatNeverReads) {
  // A backlog of 4096 messages (0.2 s of this pipeline) instead of the default 65536, so
  // that 6 s are many backlogs and the drops dominate what the sockets and backlogs hold.
  ServerOptions o = abuse_options();
  o.message_backlog = 4096;
  Served s(o, kAbusePipeline);
  Watcher w(s.port());
  Abuse abuse(s, w, "subscribe to everything, never read");
  std::vector<std::unique_ptr<Client>> sleepers;
  for (int k = 0; k < 4; ++k) {
    auto c = std::make_unique<Client>(s.port());
    const json adv = c->handshake_messages();
    json subs = json::array();
    for (const json& ch : adv["channels"]) subs.push_back({{"id", ch["id"]}, {"channelId", ch["id"]}});
    c->send({{"op", "subscribe"}, {"subscriptions", subs}});
    c->send({{"op", "subscribeParameterUpdates"}, {"parameterNames", json::array()}});
    sleepers.push_back(std::move(c));
  }
  // 4 clients x 20 kHz + 100 Hz + events for 6 s, none read: ~480 000 messages they cannot take.
  std::this_thread::sleep_for(std::chrono::seconds(6));
  const auto st = s.server().stats();
  EXPECT_GT(st.client_drops, 100000u) << "their oldest messages are dropped, and counted";
  EXPECT_EQ(st.clients, 5u) << "a client that does not read data is slow, not closed";
  abuse.check();
}

// The server stops reading a client's requests while 256 replies wait for it, and closes
// one that stays so for the idle timeout (2 s here).
TEST(ServerAbuse, AClientThatSendsRequestsButNeverReadsRepliesIsClosed) {
  ServerOptions o = abuse_options();
  o.idle_timeout_s = 2.0;
  Served s(o, kAbusePipeline);
  Watcher w(s.port());
  Abuse abuse(s, w, "requests without reading the replies");
  Client c(s.port());
  c.handshake_messages();
  // Each getParameters of everything is a ~1 KiB reply. Writes block once the server
  // stops reading and fail once it has closed the connection.
  beast::error_code ec;
  int sent = 0;
  const std::string req = json{{"op", "getParameters"}, {"id", "r"}}.dump();
  c.ws().text(true);
  const auto t0 = Clock::now();
  for (; sent < 2000000 && !ec; ++sent) c.ws().write(net::buffer(req), ec);
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_TRUE(ec) << "still accepting requests after " << sent;
  // 2 s idle timeout plus the time to fill the buffers: a Release figure (TSan took 8.8 s).
  if (!tipcast_test::kSanitized) {
    EXPECT_LT(took, 8.0) << "closed that late";
  }
  std::printf("unread replies: %d requests written before the server closed the connection after %.2f s (%s)\n", sent,
              took, ec.message().c_str());
  const auto give_up = Clock::now() + std::chrono::seconds(5);
  while (s.server().stats().clients > 1 && Clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(s.server().stats().clients, 1u);
  abuse.check();
}

TEST(ServerAbuse, NoWriteIsAcceptedWithoutTheRightToken) {
  Served s(abuse_options(), kAbusePipeline);
  Watcher w(s.port());
  Abuse abuse(s, w, "writes without the token");
  // Also watch the events and the gain's output: neither may show a change.
  Client events(s.port());
  const json adv = events.handshake_messages();
  events.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", events.channel(adv, "/runtime/events")}}}}});
  const std::string token = kToken;
  std::string upper = token;
  for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  const std::vector<std::string> targets = {
      "/", "/?token=", "/?token=wrong", "/?token=" + token.substr(0, token.size() - 1), "/?token=" + token + "x",
      "/?token=" + upper, "/?Token=" + token, "/?tok=" + token, "/?token=wrong&token=" + token,
      "/?token=" + token + "%00", "/?token=%73%33cret-tokeN", "/?token=%20" + token,
      "/?token=" + std::string(4000, 'a'), "/?x=1&token=" + token.substr(1),
  };
  int refused = 0;
  for (const auto& target : targets) {
    Client c(s.port(), target);
    ASSERT_FALSE(c.ec) << target << ": " << c.ec.message();
    c.handshake_messages();
    for (int i = 0; i < 50; ++i) {
      c.send({{"op", "setParameters"}, {"parameters", {{{"name", "/gain/gain"}, {"value", 3.0 + i}}}}, {"id", "w"}});
    }
    for (int i = 0; i < 50; ++i) {
      const json pv = c.read_op("parameterValues");  // the refusal's statuses are skipped
      EXPECT_EQ(pv["parameters"][0]["value"], 1.0) << target;
      ++refused;
    }
  }
  EXPECT_EQ(refused, 50 * static_cast<int>(targets.size()));
  EXPECT_EQ(std::get<double>(s.runtime().parameters("gain").at("gain")), 1.0);
  // Nothing changed on the wire either: a round trip, then every event so far.
  events.send({{"op", "getParameters"}, {"parameterNames", {"/gain/gain"}}, {"id", "sync"}});
  for (;;) {
    const auto f = events.read();
    if (f.binary) {
      EXPECT_EQ(json::parse(f.data.substr(13))["text"].get<std::string>().find("param gain.gain"), std::string::npos);
    } else if (f.j().value("id", "") == "sync") {
      EXPECT_EQ(f.j()["parameters"][0]["value"], 1.0);
      break;
    }
  }
  abuse.check();
  // The right token still writes (so the refusals above were about the token).
  Client writer(s.port(), "/?token=" + token);
  writer.handshake_messages();
  writer.send({{"op", "setParameters"}, {"parameters", {{{"name", "/gain/gain"}, {"value", 2.0}}}}, {"id", "ok"}});
  EXPECT_EQ(writer.read_op("parameterValues")["parameters"][0]["value"], 2.0);
}

TEST(ServerAbuse, ASetParametersFloodDoesNotHoldUpThePipeline) {
  Served s(abuse_options(), kAbusePipeline);
  Watcher w(s.port());
  Abuse abuse(s, w, "setParameters flood");
  Client writer(s.port(), std::string("/?token=") + kToken);
  writer.handshake_messages();
  Client reader_only(s.port());
  reader_only.handshake_messages();
  constexpr int kSets = 20000;
  std::atomic<int> replies{0};
  // The writer's replies are read on another thread while it writes as fast as it can.
  std::thread drain([&] {
    beast::error_code ec;
    while (replies.load() < kSets) {
      beast::flat_buffer buf;
      writer.ws().read(buf, ec);
      if (ec) {
        ADD_FAILURE() << "the writer's connection: " << ec.message();
        return;
      }
      if (beast::buffers_to_string(buf.data()).find("\"parameterValues\"") != std::string::npos) replies.fetch_add(1);
    }
  });
  const auto t0 = Clock::now();
  writer.ws().text(true);
  for (int i = 0; i < kSets; ++i) {
    const std::string m = json{{"op", "setParameters"},
                               {"id", std::to_string(i)},
                               {"parameters", {{{"name", "/gain/gain"}, {"value", 1.0 + (i % 2)}}}}}
                              .dump();
    writer.ws().write(net::buffer(m));
    // A read-only client floods too; none of its writes may land.
    if (i % 10 == 0) {
      reader_only.send({{"op", "setParameters"}, {"parameters", {{{"name", "/gain/gain"}, {"value", 7.0}}}}});
    }
  }
  drain.join();
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("setParameters flood: %d sets answered in %.2f s (%.0f/s)\n", replies.load(), took, replies.load() / took);
  EXPECT_EQ(replies.load(), kSets);
  // The last write wins: 1.0 + (19999 % 2) = 2.0, and the read-only 7.0 never appeared.
  const auto give_up = Clock::now() + std::chrono::seconds(2);
  while (std::get<double>(s.runtime().parameters("gain").at("gain")) != 2.0 && Clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(std::get<double>(s.runtime().parameters("gain").at("gain")), 2.0);
  abuse.check();
}

// Out of file descriptors, accept() fails while the connection waits in the backlog: the
// server retries every 100 ms instead of at once (which spun a network thread at 100 %),
// and accepts the waiting connections once descriptors are free again.
TEST(ServerAbuse, RunningOutOfFileDescriptorsDoesNotSpinTheAcceptLoop) {
  // UBSan's vptr check probes memory through a pipe (sanitizer_common's
  // IsAccessibleMemoryRange): with no descriptor left it fails and reports every virtual
  // call as "invalid vptr" (seen in spdlog's logger under make test-asan).
  if (tipcast_test::kSanitized) GTEST_SKIP() << "the sanitizers' runtime needs free file descriptors, which this test takes away";
  Served s(abuse_options(), kAbusePipeline);
  Watcher w(s.port());
  Abuse abuse(s, w, "out of file descriptors");
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &old), 0);
  const auto open_fds = std::distance(std::filesystem::directory_iterator("/proc/self/fd"), {});
  rlimit low = old;
  low.rlim_cur = static_cast<rlim_t>(open_fds + 40);
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &low), 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(s.port());
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::vector<int> fds;
  for (int i = 0; i < 200; ++i) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0) break;
    fds.push_back(fd);
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) break;
  }
  // Let the server try (and fail) to accept what waits in the backlog for 1 s.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto errors_before = s.server().stats().accept_errors;
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const auto errors = s.server().stats().accept_errors - errors_before;
  for (int fd : fds) ::close(fd);
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &old), 0);
  std::printf("out of file descriptors: %zu client sockets, %llu failed accepts in 1 s\n", fds.size(),
              static_cast<unsigned long long>(errors));
  EXPECT_GE(errors, 1u) << "the descriptors did not run out";
  EXPECT_LE(errors, 15u) << "the accept loop retried that often in 1 s";
  abuse.check();
}

TEST(ServerAbuse, TheRequestTimeoutIsSetInTheServerBlock) {
  ServerOptions o;
  EXPECT_EQ(o.request_timeout_s, 10.0);
  tipcast::server::apply_server_block(YAML::Load("{request_timeout: 3}"), o);
  EXPECT_EQ(o.request_timeout_s, 3.0);
  EXPECT_THROW(tipcast::server::apply_server_block(YAML::Load("{request_timeout: 0}"), o), std::runtime_error);
}

}  // namespace
