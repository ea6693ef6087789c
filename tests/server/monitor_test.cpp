// Integration tests of the monitoring server with a Boost.Beast client: HTTP routes, the
// Foxglove WebSocket handshake, advertise/subscribe and the MessageData frame layout,
// parameters with and without the token, every error path, limits, and a client that
// never reads. Each test runs a small pipeline in-process on its own free port.
#include <map>
#include <cstdio>
#include <cstring>
#include <set>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "served.hpp"
#include "tipcast/describe_json.hpp"
#include "test_support.hpp"

namespace {

using namespace server_test;

TEST(MonitorHttp, HealthzGraphDashboardAndNotFound) {
  Served s;
  auto health = http_get(s.port(), "/healthz");
  EXPECT_EQ(health.result(), http::status::ok);
  EXPECT_EQ(health.body(), "ok\n");

  auto graph = http_get(s.port(), "/api/graph");
  ASSERT_EQ(graph.result(), http::status::ok);
  EXPECT_EQ(graph[http::field::content_type], "application/json");
  const json g = json::parse(graph.body());
  EXPECT_EQ(g["pipeline"], "monitor_test");
  ASSERT_EQ(g["nodes"].size(), 2u);
  const json& gain = g["nodes"][1];
  EXPECT_EQ(gain["name"], "gain");
  EXPECT_EQ(gain["kind"], "basic.gain");
  EXPECT_EQ(gain["inputs"][0]["topic"], "/src/out");
  EXPECT_EQ(gain["outputs"][0]["topic"], "/gain/out");
  bool found = false;
  for (const json& p : gain["params"]) {
    if (p["name"] == "gain") {
      found = true;
      EXPECT_EQ(p["path"], "/gain/gain");
      EXPECT_EQ(p["type"], "double");
      EXPECT_EQ(p["value"], 1.0);
      EXPECT_EQ(p["runtime"], true);
    }
  }
  EXPECT_TRUE(found);
  EXPECT_TRUE(gain["counters"].contains("in"));
  // The shared forms (tipcast/describe_json.hpp): each parameter the schema of `tipcast
  // plugins --json` with "path" its Foxglove name and its "value"; the counters those of
  // the run summary's nodes.
  const tipcast::Graph& graph_of_run = s.runtime().graph();
  const tipcast::GraphNode& gain_node = graph_of_run.nodes[graph_of_run.find_node("gain")];
  ASSERT_EQ(gain["params"].size(), gain_node.spec.params().size());
  for (std::size_t i = 0; i < gain_node.spec.params().size(); ++i) {
    json expected = tipcast::param_spec_to_json(gain_node.spec.params()[i]);
    expected["path"] = "/gain/" + gain_node.spec.params()[i].name;
    expected["value"] = gain["params"][i]["value"];
    EXPECT_EQ(gain["params"][i], expected);
  }
  std::set<std::string> counter_keys, summary_keys;
  for (const auto& [key, value] : gain["counters"].items()) counter_keys.insert(key);
  const json summary_form = tipcast::node_stats_to_json(tipcast::NodeStats{});
  for (const auto& [key, value] : summary_form.items()) summary_keys.insert(key);
  EXPECT_EQ(counter_keys, summary_keys);
  EXPECT_EQ(gain["counters"]["kind"], "basic.gain");
  EXPECT_TRUE(g["lateness"].contains("max_s"));
  EXPECT_TRUE(g["server"].contains("clients"));

  auto page = http_get(s.port(), "/");
  EXPECT_EQ(page.result(), http::status::ok);
  EXPECT_NE(page[http::field::content_type].find("text/html"), beast::string_view::npos);
  EXPECT_NE(page.body().find("<html"), std::string::npos);

  EXPECT_EQ(http_get(s.port(), "/nope").result(), http::status::not_found);
  EXPECT_EQ(http_get(s.port(), "/healthz", http::verb::post).result(), http::status::method_not_allowed);
}

TEST(MonitorHttp, MalformedAndOversizedRequestsAreRefused) {
  Served s;
  EXPECT_EQ(http_get(s.port(), "", http::verb::get, "NOT HTTP AT ALL\r\n\r\n").result(), http::status::bad_request);
  const std::string huge = "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(20000, 'a') + "\r\n\r\n";
  EXPECT_EQ(http_get(s.port(), "", http::verb::get, huge).result(), http::status::payload_too_large);
  const std::string body = "POST /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: 1000000\r\n\r\n";
  EXPECT_EQ(http_get(s.port(), "", http::verb::get, body).result(), http::status::payload_too_large);
  // The server is unharmed.
  EXPECT_EQ(http_get(s.port(), "/healthz").body(), "ok\n");
}

TEST(MonitorWebSocket, HandshakeNeedsTheSubprotocolAndEchoesIt) {
  Served s;
  Client without(s.port(), "/", false);
  EXPECT_TRUE(without.ec);
  EXPECT_EQ(upgrade_status(s.port(), "/", false), http::status::bad_request);
  EXPECT_EQ(upgrade_status(s.port(), "/elsewhere", true), http::status::not_found);
  Client wrong_path(s.port(), "/elsewhere");
  EXPECT_TRUE(wrong_path.ec);

  Client c(s.port());
  ASSERT_FALSE(c.ec) << c.ec.message();
  EXPECT_EQ(c.response[http::field::sec_websocket_protocol], "foxglove.websocket.v1");
  const json adv = c.handshake_messages();
  const json& info = c.server_info;
  EXPECT_EQ(info["op"], "serverInfo");
  const auto caps = info["capabilities"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(caps.begin(), caps.end(), "parameters"), caps.end());
  EXPECT_NE(std::find(caps.begin(), caps.end(), "parametersSubscribe"), caps.end());
  EXPECT_FALSE(info["sessionId"].get<std::string>().empty());
  EXPECT_GE(s.server().stats().clients_refused, 2u);

  // A fresh session id per server.
  Served other;
  Client c2(other.port());
  c2.handshake_messages();
  EXPECT_NE(c2.server_info["sessionId"], info["sessionId"]);
}

TEST(MonitorWebSocket, AdvertisesEveryTopicWithJsonSchema) {
  Served s;
  Client c(s.port());
  const json adv = c.handshake_messages();
  std::map<std::string, json> by_topic;
  for (const json& ch : adv["channels"]) by_topic[ch["topic"]] = ch;
  ASSERT_EQ(by_topic.size(), 3u);  // runtime/events, src/out, gain/out
  for (const char* t : {"/runtime/events", "/src/out", "/gain/out"}) {
    ASSERT_TRUE(by_topic.count(t)) << t;
    EXPECT_EQ(by_topic[t]["encoding"], "json");
    EXPECT_EQ(by_topic[t]["schemaEncoding"], "jsonschema");
    const json schema = json::parse(by_topic[t]["schema"].get<std::string>());
    EXPECT_EQ(schema["type"], "object");
    EXPECT_TRUE(schema["properties"].contains("t"));
  }
  EXPECT_EQ(by_topic["/gain/out"]["schemaName"], "tipcast.scalar");
  EXPECT_TRUE(json::parse(by_topic["/gain/out"]["schema"].get<std::string>())["properties"].contains("value"));
}

TEST(MonitorWebSocket, SubscribeStreamsBinaryMessageDataAndUnsubscribeStops) {
  Served s;
  Client c(s.port());
  const std::uint32_t ch = c.channel(c.handshake_messages(), "/gain/out");
  c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 7}, {"channelId", ch}}}}});
  std::uint64_t last_seq = 0;
  for (int i = 0; i < 5; ++i) {
    const auto f = c.read_binary();
    ASSERT_GT(f.data.size(), 13u);
    const auto* b = reinterpret_cast<const unsigned char*>(f.data.data());
    EXPECT_EQ(b[0], 0x01);
    std::uint32_t sub = 0;
    for (int k = 0; k < 4; ++k) sub |= static_cast<std::uint32_t>(b[1 + k]) << (8 * k);
    std::uint64_t ts = 0;
    for (int k = 0; k < 8; ++k) ts |= static_cast<std::uint64_t>(b[5 + k]) << (8 * k);
    EXPECT_EQ(sub, 7u);
    const json payload = json::parse(f.data.substr(13));
    EXPECT_EQ(payload["value"], 1.0);
    EXPECT_EQ(static_cast<double>(ts), std::round(payload["t"].get<double>() * 1e9));
    if (i > 0) {
      EXPECT_GT(payload["seq"].get<std::uint64_t>(), last_seq);
    }
    last_seq = payload["seq"];
  }
  c.send({{"op", "unsubscribe"}, {"subscriptionIds", {7}}});
  // After the unsubscribe, an unknown op's status arrives and no data follows it: the
  // server handles a client's messages in order, and data queued before it was dropped.
  c.send({{"op", "ping?"}});
  for (;;) {
    const auto f = c.read();
    if (!f.binary && f.j()["op"] == "status") break;
  }
  c.send({{"op", "getParameters"}, {"parameterNames", {"/gain/gain"}}, {"id", "after"}});
  for (;;) {
    const auto f = c.read();
    ASSERT_FALSE(f.binary) << "data after unsubscribe";
    if (f.j()["op"] == "parameterValues") break;
  }
}

TEST(MonitorWebSocket, EveryErrorGetsAStatus) {
  Served s;
  Client c(s.port());
  const std::uint32_t ch = c.channel(c.handshake_messages(), "/gain/out");
  auto expect_error = [&](const json& msg, const std::string& words) {
    c.send(msg);
    const json st = c.read_status();
    EXPECT_EQ(st["level"], 2) << st.dump();
    EXPECT_NE(st["message"].get<std::string>().find(words), std::string::npos) << st.dump();
  };
  expect_error({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", 999}}}}}, "unknown channel 999");
  c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", ch}}}}});
  expect_error({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", ch}}}}}, "already in use");
  expect_error({{"op", "subscribe"}, {"subscriptions", "nope"}}, "must be an array");
  expect_error({{"op", "unsubscribe"}, {"subscriptionIds", {42}}}, "unknown subscription id 42");
  expect_error({{"op", "frobnicate"}}, "unknown op 'frobnicate'");
  expect_error({{"op", "advertise"}, {"channels", json::array()}}, "not supported");
  expect_error({{"no_op", 1}}, "string 'op'");
  c.send_raw("{this is not json");
  EXPECT_NE(c.read_status()["message"].get<std::string>().find("malformed JSON"), std::string::npos);
  c.send_raw(std::string("\x01\x00\x00\x00\x00", 5), true);
  EXPECT_NE(c.read_status()["message"].get<std::string>().find("binary"), std::string::npos);
  expect_error({{"op", "getParameters"}, {"parameterNames", {"/gain/nothing"}}}, "unknown parameter '/gain/nothing'");
  // Still connected and served after all that.
  c.send({{"op", "getParameters"}, {"parameterNames", {"/gain/gain"}}, {"id", "x"}});
  json reply;
  do {
    reply = c.read_op("parameterValues");
  } while (!reply.contains("id"));
  EXPECT_EQ(reply["id"], "x");
  EXPECT_EQ(reply["parameters"][0]["value"], 1.0);
}

TEST(MonitorWebSocket, OversizedMessageClosesOnlyThatClient) {
  ServerOptions o = Served::make_options();
  o.max_message_bytes = 4096;
  Served s(o);
  Client big(s.port());
  big.handshake_messages();
  big.send_raw(R"({"op":"getParameters","id":")" + std::string(10000, 'x') + "\"}");
  beast::error_code ec;
  beast::flat_buffer buf;
  for (int i = 0; i < 100 && !ec; ++i) big.ws().read(buf, ec);
  // The server ends the connection (Beast sends close code 1009 and tears the socket
  // down, which the client may see as either) rather than the read timing out.
  ASSERT_TRUE(ec);
  EXPECT_NE(ec, net::error::would_block);
  EXPECT_NE(ec, net::error::try_again);
  if (ec == websocket::error::closed) {
    EXPECT_EQ(big.ws().reason().code, websocket::close_code::too_big);
  }
  Client fine(s.port());
  ASSERT_FALSE(fine.ec);
  fine.handshake_messages();
}

TEST(MonitorWebSocket, MaxClientsRefusesTheNextWith503) {
  ServerOptions o = Served::make_options();
  o.max_clients = 2;
  Served s(o);
  Client a(s.port()), b(s.port());
  a.handshake_messages();
  b.handshake_messages();
  Client c(s.port());
  EXPECT_TRUE(c.ec);
  EXPECT_EQ(upgrade_status(s.port(), "/", true), http::status::service_unavailable);
  EXPECT_EQ(s.server().stats().clients, 2u);
}

// Browsers do not ping, so the server does: a client that answers nothing (it never reads,
// so never pongs) is closed once the idle timeout passes; one that reads stays.
TEST(MonitorWebSocket, IdleClientsAreClosedAndReadingClientsKept) {
  ServerOptions o = Served::make_options();
  o.idle_timeout_s = 1.0;
  Served s(o);
  Client silent(s.port());
  silent.handshake_messages();
  Client alive(s.port());
  alive.handshake_messages();
  EXPECT_EQ(s.server().stats().clients, 2u);
  // `alive` keeps reading (and so answers the pings) until `silent` has been dropped.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (s.server().stats().clients > 1 && std::chrono::steady_clock::now() < give_up) {
    alive.send({{"op", "getParameters"}, {"parameterNames", {"/gain/gain"}}, {"id", "keep"}});
    alive.read_op("parameterValues");
  }
  EXPECT_EQ(s.server().stats().clients, 1u);
  beast::error_code ec;
  beast::flat_buffer buf;
  for (int i = 0; i < 100 && !ec; ++i) silent.ws().read(buf, ec);
  EXPECT_TRUE(ec);
  alive.send({{"op", "getParameters"}, {"parameterNames", {"/gain/gain"}}, {"id", "still"}});
  EXPECT_EQ(alive.read_op("parameterValues")["id"], "still");
}

TEST(MonitorParameters, GetParametersListsEveryNodeParameterWithFloat64) {
  Served s;
  Client c(s.port());
  c.handshake_messages();
  c.send({{"op", "getParameters"}, {"parameterNames", json::array()}, {"id", "all"}});
  const json pv = c.read_op("parameterValues");
  EXPECT_EQ(pv["id"], "all");
  std::map<std::string, json> by_name;
  for (const json& p : pv["parameters"]) by_name[p["name"]] = p;
  ASSERT_TRUE(by_name.count("/gain/gain"));
  EXPECT_EQ(by_name["/gain/gain"]["value"], 1.0);
  EXPECT_EQ(by_name["/gain/gain"]["type"], "float64");
  ASSERT_TRUE(by_name.count("/src/shape"));
  EXPECT_EQ(by_name["/src/shape"]["value"], "constant");
  EXPECT_FALSE(by_name["/src/shape"].contains("type"));
  EXPECT_TRUE(by_name.count("/src/rate"));
}

TEST(MonitorParameters, WritesWithoutTheTokenAreRefused) {
  Served s;
  for (const std::string target : {"/", "/?token=wrong"}) {
    Client c(s.port(), target);
    c.handshake_messages();
    if (target != "/") {
      EXPECT_EQ(c.read_status()["level"], 1);
    }
    c.send({{"op", "setParameters"}, {"parameters", {{{"name", "/gain/gain"}, {"value", 3.0}}}}, {"id", "w"}});
    const json st = c.read_status();
    EXPECT_EQ(st["level"], 2);
    EXPECT_NE(st["message"].get<std::string>().find("read-only"), std::string::npos);
    const json pv = c.read_op("parameterValues");
    EXPECT_EQ(pv["parameters"][0]["value"], 1.0);
  }
  EXPECT_EQ(std::get<double>(s.runtime().parameters("gain").at("gain")), 1.0);
}

TEST(MonitorParameters, NoConfiguredTokenMeansWritesAreOff) {
  ServerOptions o = Served::make_options();
  o.token.clear();
  Served s(o);
  Client c(s.port(), "/?token=");
  c.handshake_messages();
  c.send({{"op", "setParameters"}, {"parameters", {{{"name", "/gain/gain"}, {"value", 3.0}}}}});
  const json st = c.read_status();
  EXPECT_EQ(st["level"], 2);
  EXPECT_NE(st["message"].get<std::string>().find("writes are off"), std::string::npos);
}

TEST(MonitorParameters, WithTheTokenASetReachesThePipelineAndIsPushed) {
  Served s;
  Client watcher(s.port());  // read-only, but may watch
  const json adv = watcher.handshake_messages();
  watcher.send({{"op", "subscribeParameterUpdates"}, {"parameterNames", {"/gain/gain"}}});
  watcher.send({{"op", "subscribe"},
                {"subscriptions",
                 {{{"id", 1}, {"channelId", watcher.channel(adv, "/gain/out")}},
                  {{"id", 2}, {"channelId", watcher.channel(adv, "/runtime/events")}}}}});
  // Round trip so the subscriptions are in place before the change.
  watcher.send({{"op", "getParameters"}, {"parameterNames", {"/gain/gain"}}, {"id", "sync"}});
  watcher.read_op("parameterValues");

  Client writer(s.port(), std::string("/?token=") + kToken);
  writer.handshake_messages();
  writer.send({{"op", "setParameters"}, {"parameters", {{{"name", "/gain/gain"}, {"value", 2.5}}}}, {"id", "set1"}});
  const json reply = writer.read_op("parameterValues");
  EXPECT_EQ(reply["id"], "set1");
  EXPECT_EQ(reply["parameters"][0]["value"], 2.5);
  EXPECT_EQ(reply["parameters"][0]["type"], "float64");

  bool pushed = false, event = false, data = false;
  for (int n = 0; n < 3000 && !(pushed && event && data); ++n) {
    const auto f = watcher.read();
    if (f.binary) {
      const json p = json::parse(f.data.substr(13));
      if (f.data[1] == 1 && p["value"] == 2.5) data = true;
      if (f.data[1] == 2 && p["text"].get<std::string>().find("param gain.gain = 2.5") != std::string::npos) {
        event = true;
      }
    } else {
      const json j = f.j();
      if (j["op"] == "parameterValues" && !j.contains("id") && j["parameters"][0]["name"] == "/gain/gain" &&
          j["parameters"][0]["value"] == 2.5) {
        pushed = true;
      }
    }
  }
  EXPECT_TRUE(pushed) << "parameterValues push to the parameter subscriber";
  EXPECT_TRUE(event) << "the change on /runtime/events";
  EXPECT_TRUE(data) << "the gain's output at the new gain";
  EXPECT_EQ(std::get<double>(s.runtime().parameters("gain").at("gain")), 2.5);
}

// The server hears parameter changes from the runtime (Runtime::add_parameter_observer),
// not by comparing parameter maps: a value set and set back before the node gets it is
// pushed twice, in order, to a subscriber (a comparison would see no change at all and
// push nothing), each as soon as the node has it.
TEST(MonitorParameters, RuntimeChangesArePushedInOrderAsTheNodeGetsThem) {
  Served s(Served::make_options(), kPipeline, tipcast::ClockMode::realtime, 600, /*start_now=*/false);
  Client watcher(s.port());
  watcher.handshake_messages();
  watcher.send({{"op", "subscribeParameterUpdates"}, {"parameterNames", {"/gain/gain"}}});
  // Round trip so the subscription is in place before the changes.
  watcher.send({{"op", "getParameters"}, {"parameterNames", {"/gain/gain"}}, {"id", "sync"}});
  EXPECT_EQ(watcher.read_op("parameterValues")["id"], "sync");

  // Both accepted before the run: the node gets them one after the other at its start.
  if (const auto why = s.runtime().set_parameter("gain", "gain", 2.5)) FAIL() << *why;
  if (const auto why = s.runtime().set_parameter("gain", "gain", 1.0)) FAIL() << *why;
  s.start();
  std::vector<double> pushed;
  auto next_push = [&] {
    const json j = watcher.read_op("parameterValues");  // gives up after 10 s
    EXPECT_FALSE(j.contains("id")) << j.dump();
    EXPECT_EQ(j["parameters"].size(), 1u) << j.dump();
    EXPECT_EQ(j["parameters"][0]["name"], "/gain/gain");
    EXPECT_EQ(j["parameters"][0]["type"], "float64");
    return j["parameters"][0]["value"].get<double>();
  };
  pushed.push_back(next_push());
  pushed.push_back(next_push());
  EXPECT_EQ(pushed, (std::vector<double>{2.5, 1.0}));

  // While running: the push follows the change (the time is reported, not asserted).
  const auto t0 = std::chrono::steady_clock::now();
  if (const auto why = s.runtime().set_parameter("gain", "gain", 4.0)) FAIL() << *why;
  EXPECT_EQ(next_push(), 4.0);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("push_ms", std::to_string(ms));
  std::printf("set_parameter to parameterValues push: %.2f ms\n", ms);
}

TEST(MonitorParameters, RefusedWritesSayWhy) {
  Served s;
  Client c(s.port(), std::string("/?token=") + kToken);
  c.handshake_messages();
  auto expect_refused = [&](const json& param, const std::string& words) {
    c.send({{"op", "setParameters"}, {"parameters", {param}}});
    const json st = c.read_status();
    EXPECT_EQ(st["level"], 2) << st.dump();
    EXPECT_NE(st["message"].get<std::string>().find(words), std::string::npos) << st.dump();
  };
  expect_refused({{"name", "/src/rate"}, {"value", 10.0}}, "cannot change while running");
  expect_refused({{"name", "/src/frequency"}, {"value", -1.0}}, "src.frequency");
  expect_refused({{"name", "/gain/gain"}, {"value", "loud"}}, "is double");
  expect_refused({{"name", "/gain/nothing"}, {"value", 1.0}}, "unknown parameter");
  expect_refused({{"name", "gain.gain"}, {"value", 1.0}}, "unknown parameter");
  expect_refused({{"name", "/gain/gain"}}, "cannot be unset");
  EXPECT_EQ(std::get<double>(s.runtime().parameters("gain").at("gain")), 1.0);
}

// A client that reads gets every message of a 20 kHz topic, in order, and they reach it many
// frames to a socket write (the server drains the pipeline every millisecond and writes what
// waits for a client at once); with coalesce off each frame is its own write.
TEST(MonitorSendPath, AClientThatReadsGetsEveryMessageManyFramesPerWrite) {
  constexpr const char* kBurst = R"(
name: burst
clock: realtime
duration: 600
nodes:
  src: {kind: basic.signal, params: {shape: sine, rate: 20000}}
  slow: {kind: basic.signal, params: {shape: constant, amplitude: 1, rate: 50}}
)";
  for (const bool coalesce : {true, false}) {
    ServerOptions o = Served::make_options();
    o.coalesce = coalesce;
    Served s(o, kBurst, tipcast::ClockMode::realtime, 600, false);
    Client c(s.port());
    const json adv = c.handshake_messages();
    const std::uint32_t fast = c.channel(adv, "/src/out"), slow = c.channel(adv, "/slow/out");
    c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", fast}}, {{"id", 2}, {"channelId", slow}}}}});
    c.send({{"op", "getParameters"}, {"parameterNames", {"/slow/rate"}}, {"id", "sync"}});
    c.read_op("parameterValues");
    s.start();
    std::map<std::uint32_t, std::uint64_t> next_seq;
    std::uint64_t received = 0, gaps = 0;
    while (received < 30000) {
      const auto f = c.read_binary();
      ASSERT_GE(f.data.size(), 13u);
      std::uint32_t sub = 0;
      std::memcpy(&sub, f.data.data() + 1, 4);
      const json m = json::parse(f.data.substr(13));
      const std::uint64_t seq = m["seq"];
      if (next_seq.count(sub) && seq != next_seq[sub]) ++gaps;
      next_seq[sub] = seq + 1;
      ++received;
    }
    const auto st = s.server().stats();
    s.stop();
    EXPECT_EQ(gaps, 0u) << "coalesce " << coalesce;
    EXPECT_EQ(st.client_drops, 0u) << "coalesce " << coalesce;
    EXPECT_TRUE(next_seq.count(2)) << "the slow topic is not starved";
    ASSERT_GT(st.socket_writes, 0u);
    const double per_write = static_cast<double>(st.messages_sent) / static_cast<double>(st.socket_writes);
    std::printf("coalesce %d: %llu messages in %llu socket writes (%.1f per write)\n", coalesce,
                static_cast<unsigned long long>(st.messages_sent), static_cast<unsigned long long>(st.socket_writes), per_write);
    if (coalesce) {
      EXPECT_GT(per_write, 4.0) << "20 messages a millisecond go out together";
    } else {
      EXPECT_LE(per_write, 1.0) << "one frame per write";
    }
  }
}

// GET /api/history: the min/max buckets of what the pipeline published, subscribed or not;
// a bad query is a 400 saying why; with the history off, 404.
TEST(MonitorHttp, HistoryAnswersTheRecentBucketsOfEveryNumericTopic) {
  Served s;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (s.runtime().now() < tipcast::seconds_to_time(0.5) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GE(s.runtime().now(), tipcast::seconds_to_time(0.5));
  auto r = http_get(s.port(), "/api/history?topics=/gain/out,/no/such&seconds=10");
  ASSERT_EQ(r.result(), http::status::ok) << r.body();
  EXPECT_EQ(r[http::field::content_type], "application/json");
  const json h = json::parse(r.body());
  EXPECT_EQ(h["window_s"], 30.0);
  EXPECT_EQ(h["unknown"], json::array({"/no/such"}));
  const json& gain = h["topics"]["/gain/out"];
  EXPECT_EQ(gain["type"], "scalar");
  EXPECT_EQ(gain["fields"], json::array({"value"}));
  ASSERT_GE(gain["t"].size(), 40u) << "0.5 s of a 200 Hz topic in 10 ms buckets";
  for (std::size_t i = 0; i < gain["t"].size(); ++i) {
    EXPECT_EQ(gain["min"]["value"][i], 1.0);
    EXPECT_EQ(gain["max"]["value"][i], 1.0);
  }
  EXPECT_EQ(s.server().stats().history_requests, 1u);
  const auto bad = http_get(s.port(), "/api/history?seconds=soon");
  EXPECT_EQ(bad.result(), http::status::bad_request);
  EXPECT_NE(bad.body().find("seconds"), std::string::npos) << bad.body();

  ServerOptions off = Served::make_options();
  off.history_s = 0;
  Served without(off);
  EXPECT_EQ(http_get(without.port(), "/api/history").result(), http::status::not_found);
}

// A client that subscribes to a fast topic and never reads: the pipeline still runs to its
// end without losing a message between its nodes, and the server drops (and counts) the
// client's oldest messages instead.
TEST(MonitorBackpressure, AClientThatNeverReadsCannotHoldUpThePipeline) {
  constexpr const char* kFast = R"(
name: flood
nodes:
  src: {kind: basic.signal, params: {shape: sine, rate: 100000}}
  gain: {kind: basic.gain, inputs: {in: src/out}}
)";
  ServerOptions o = Served::make_options();
  o.message_backlog = 64;
  // Fast clock, 20 s simulated = 2 million messages per topic: far more than sockets buffer.
  Served s(o, kFast, tipcast::ClockMode::fast, 20.0, false);
  Client sleeper(s.port());
  const std::uint32_t ch = sleeper.channel(sleeper.handshake_messages(), "/gain/out");
  sleeper.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 3}, {"channelId", ch}}}}});
  sleeper.send({{"op", "getParameters"}, {"parameterNames", {"/gain/gain"}}, {"id", "sync"}});
  sleeper.read_op("parameterValues");  // the subscription is in place
  s.start();                           // and the client reads nothing more until the run ends
  const tipcast::RunResult r = s.join();
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.sim_end, tipcast::seconds_to_time(20.0));
  for (const auto& n : r.nodes) EXPECT_EQ(n.dropped, 0u) << n.name;
  const auto stats = s.server().stats();
  EXPECT_GT(stats.client_drops, 0u);
  // Reading at last, the client finds a warning that counts what it lost.
  const json st = sleeper.read_status();
  EXPECT_EQ(st["level"], 1);
  EXPECT_NE(st["message"].get<std::string>().find("dropped"), std::string::npos);
}

// Starting the network threads can fail (the process is out of threads or of address space
// for their stacks): the server then stops the threads it started and throws, where it used
// to leave the constructor with joinable threads (std::terminate). Run in a child process
// whose address space is limited to what it has plus 24 MiB: three 8 MiB stacks at most.
TEST(MonitorServerOptions, NetworkThreadsThatCannotStartAreAnError) {
  if (tipcast_test::kSanitized) GTEST_SKIP() << "RLIMIT_AS cannot be used with AddressSanitizer or ThreadSanitizer";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto runtime = std::make_unique<tipcast::Runtime>(tipcast_test::build_pipeline(kPipeline), tipcast::RunOptions{});
    ServerOptions o = Served::make_options();
    o.threads = 16;
    std::size_t pages = 0;
    std::ifstream("/proc/self/statm") >> pages;
    const rlim_t limit = static_cast<rlim_t>(pages) * static_cast<rlim_t>(sysconf(_SC_PAGESIZE)) + (24u << 20);
    const rlimit as{limit, limit};
    if (setrlimit(RLIMIT_AS, &as) != 0) _exit(3);
    try {
      auto server = tipcast::server::start_monitor(*runtime, o);
      _exit(4);  // 16 stacks of 8 MiB fitted: the limit did not bite
    } catch (const std::runtime_error& e) {
      _exit(std::string(e.what()).find("monitor: cannot start network thread") == 0 ? 0 : 5);
    } catch (...) {
      _exit(6);
    }
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "the child died of signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0) << "3: setrlimit failed, 4: no failure, 5: another message, 6: another exception";
}

TEST(MonitorServerOptions, ServerBlockAndBadAddresses) {
  ServerOptions o;
  tipcast::server::apply_server_block(YAML::Load("{listen: '127.0.0.1:9000', max_clients: 3, message_backlog: 10, "
                                                 "idle_timeout: 5, max_message_bytes: 2048, max_connections: 7}"),
                                      o);
  EXPECT_EQ(o.listen, "127.0.0.1:9000");
  EXPECT_EQ(o.max_clients, 3u);
  EXPECT_EQ(o.max_connections, 7u);
  EXPECT_THROW(tipcast::server::apply_server_block(YAML::Load("{max_connections: 0}"), o), std::runtime_error);
  EXPECT_EQ(o.message_backlog, 10u);
  EXPECT_EQ(o.idle_timeout_s, 5.0);
  EXPECT_EQ(o.max_message_bytes, 2048u);
  EXPECT_THROW(tipcast::server::apply_server_block(YAML::Load("{max_clients: 0}"), o), std::runtime_error);
  EXPECT_THROW(tipcast::server::apply_server_block(YAML::Load("{message_backlog: lots}"), o), std::runtime_error);
  // A key it does not know (or the old per-subscription queue_size) is an error naming it.
  try {
    tipcast::server::apply_server_block(YAML::Load("{max_client: 3}"), o);
    ADD_FAILURE() << "accepted an unknown key";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "server: unknown key 'max_client'; did you mean 'max_clients'?");
  }
  EXPECT_THROW(tipcast::server::apply_server_block(YAML::Load("{queue_size: 10}"), o), std::runtime_error);

  tipcast::Runtime rt(tipcast_test::build_pipeline(kPipeline), tipcast::RunOptions{});
  for (const char* bad : {"nowhere", "127.0.0.1:99999", "example.com:80", "127.0.0.1:x"}) {
    ServerOptions b;
    b.listen = bad;
    EXPECT_THROW(tipcast::server::start_monitor(rt, b), std::runtime_error) << bad;
  }
  // A port in use is refused with the address in the message.
  Served s;
  ServerOptions taken;
  taken.listen = "127.0.0.1:" + std::to_string(s.port());
  try {
    tipcast::server::start_monitor(rt, taken);
    ADD_FAILURE() << "bound a port in use";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(taken.listen), std::string::npos);
  }
}

}  // namespace
