#include "protocol.hpp"

#include <algorithm>

#include "image_channel.hpp"
#include "tipcast/describe_json.hpp"
#include "tipcast/message_codec.hpp"
#include "tipcast/param_json.hpp"

namespace tipcast::server::protocol {

using nlohmann::json;

std::vector<Channel> make_channels(const Graph& graph) {
  std::vector<Channel> out;
  for (std::size_t i = 0; i < graph.topics.size(); ++i) {
    const Topic& t = graph.topics[i];
    if (t.type == MessageType::any) continue;
    Channel c;
    c.id = channel_id_of_topic(static_cast<int>(i));
    c.topic = static_cast<int>(i);
    c.name = "/";
    c.name.append(t.name);
    c.type = t.type;
    c.image = t.type == MessageType::image;
    c.frame_id = t.producer >= 0 ? graph.nodes[static_cast<std::size_t>(t.producer)].name : std::string("tipcast");
    out.push_back(std::move(c));
  }
  return out;
}

json server_info(const std::string& pipeline, const std::string& session_id) {
  return {{"op", "serverInfo"},
          {"name", "tipcast " + pipeline},
          {"capabilities", json::array({"parameters", "parametersSubscribe"})},
          {"metadata", {{"pipeline", pipeline}}},
          {"sessionId", session_id}};
}

json advertise(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const Channel& c : channels) {
    std::string schema_name = c.image ? kCompressedImageSchemaName : "tipcast.";
    if (!c.image) schema_name.append(message_type_name(c.type));
    list.push_back({{"id", c.id},
                    {"topic", c.name},
                    {"encoding", "json"},
                    {"schemaName", schema_name},
                    {"schemaEncoding", "jsonschema"},
                    {"schema", (c.image ? compressed_image_schema() : message_json_schema(c.type)).dump()}});
  }
  return {{"op", "advertise"}, {"channels", list}};
}

json status(int level, const std::string& message) {
  return {{"op", "status"}, {"level", level}, {"message", message}};
}

std::string parameter_name(const std::string& node, const std::string& param) {
  std::string s = "/";
  s.append(node).append("/").append(param);
  return s;
}

std::optional<ParamRef> split_parameter_name(std::string_view name) {
  if (name.size() < 4 || name.front() != '/') return std::nullopt;
  const auto slash = name.find('/', 1);
  if (slash == std::string_view::npos || slash == 1 || slash + 1 >= name.size()) return std::nullopt;
  if (name.find('/', slash + 1) != std::string_view::npos) return std::nullopt;
  return ParamRef{std::string(name.substr(1, slash - 1)), std::string(name.substr(slash + 1))};
}

json parameter_entry(const std::string& name, const ParamSpec& spec, const ParamValue& value) {
  json e = {{"name", name}, {"value", param_value_to_json(value)}};
  if (spec.type == ParamType::number) e["type"] = "float64";
  if (spec.type == ParamType::number_list) e["type"] = "float64_array";
  return e;
}

json parameter_entries(const Runtime& runtime, const std::vector<std::string>& names,
                       std::vector<std::string>* unknown) {
  const Graph& g = runtime.graph();
  json out = json::array();
  auto add_node = [&](const GraphNode& n, const std::string* only) {
    const auto values = runtime.parameters(n.name);
    for (const ParamSpec& spec : n.spec.params()) {
      if (only && spec.name != *only) continue;
      auto it = values.find(spec.name);
      if (it == values.end()) continue;
      out.push_back(parameter_entry(parameter_name(n.name, spec.name), spec, it->second));
    }
  };
  if (names.empty()) {
    for (const GraphNode& n : g.nodes) add_node(n, nullptr);
    return out;
  }
  for (const std::string& name : names) {
    const auto ref = split_parameter_name(name);
    const int node = ref ? g.find_node(ref->node) : -1;
    if (node < 0 || !g.nodes[node].spec.find_param(ref->param)) {
      if (unknown) unknown->push_back(name);
      continue;
    }
    add_node(g.nodes[node], &ref->param);
  }
  return out;
}

json parameter_values(json entries, const std::optional<std::string>& id) {
  json j = {{"op", "parameterValues"}, {"parameters", std::move(entries)}};
  if (id) j["id"] = *id;
  return j;
}

std::array<std::uint8_t, 13> message_data_header(std::uint32_t subscription_id, std::uint64_t timestamp_ns) {
  std::array<std::uint8_t, 13> h{};
  h[0] = 0x01;
  for (int i = 0; i < 4; ++i) h[1 + i] = static_cast<std::uint8_t>(subscription_id >> (8 * i));
  for (int i = 0; i < 8; ++i) h[5 + i] = static_cast<std::uint8_t>(timestamp_ns >> (8 * i));
  return h;
}

namespace {

std::optional<std::uint32_t> as_u32(const json& v) {
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0)) return std::nullopt;
  const auto n = v.get<std::uint64_t>();
  if (n > 0xffffffffull) return std::nullopt;
  return static_cast<std::uint32_t>(n);
}

ClientMessage refused(std::string why) {
  ClientMessage m;
  m.error = std::move(why);
  return m;
}

/// Reads `parameterNames` (absent: every parameter); false after setting the refusal.
bool read_names(const json& j, const char* op, ClientMessage& m) {
  if (!j.contains("parameterNames")) return true;
  const json& list = j["parameterNames"];
  if (!list.is_array() || !std::all_of(list.begin(), list.end(), [](const json& e) { return e.is_string(); })) {
    m.op = ClientMessage::Op::refused;
    m.error = std::string(op) + ": 'parameterNames' must be an array of strings";
    return false;
  }
  m.names = list.get<std::vector<std::string>>();
  return true;
}

std::optional<std::string> read_id(const json& j) {
  if (j.contains("id") && j["id"].is_string()) return j["id"].get<std::string>();
  return std::nullopt;
}

}  // namespace

ClientMessage parse_client_message(std::string_view data, bool text) {
  using Op = ClientMessage::Op;
  if (!text) return refused("binary client messages are not supported (no clientPublish or services)");
  const json j = json::parse(data, nullptr, false);
  if (j.is_discarded()) return refused("malformed JSON: cannot parse the message");
  if (!j.is_object() || !j.contains("op") || !j["op"].is_string()) {
    return refused("malformed message: expected a JSON object with a string 'op'");
  }
  const std::string& op = j["op"].get_ref<const std::string&>();
  ClientMessage m;
  if (op == "subscribe") {
    if (!j.contains("subscriptions") || !j["subscriptions"].is_array()) {
      return refused("subscribe: 'subscriptions' must be an array");
    }
    m.op = Op::subscribe;
    for (const json& s : j["subscriptions"]) {
      ClientMessage::Subscription sub;
      if (!s.is_object() || !s.contains("id") || !s.contains("channelId")) {
        sub.error = "subscribe: each subscription needs 'id' and 'channelId'";
      } else {
        const auto id = as_u32(s["id"]);
        const auto channel = as_u32(s["channelId"]);
        if (!id || !channel) {
          sub.error = "subscribe: 'id' and 'channelId' must be unsigned 32-bit integers";
        } else {
          sub.id = *id;
          sub.channel = *channel;
        }
      }
      m.subscriptions.push_back(std::move(sub));
    }
    return m;
  }
  if (op == "unsubscribe") {
    if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array()) {
      return refused("unsubscribe: 'subscriptionIds' must be an array");
    }
    m.op = Op::unsubscribe;
    for (const json& v : j["subscriptionIds"]) m.unsubscriptions.push_back({as_u32(v), v.dump()});
    return m;
  }
  if (op == "getParameters") {
    m.op = Op::get_parameters;
    read_names(j, "getParameters", m);
    m.id = read_id(j);
    return m;
  }
  if (op == "setParameters") {
    if (!j.contains("parameters") || !j["parameters"].is_array()) {
      return refused("setParameters: 'parameters' must be an array");
    }
    m.op = Op::set_parameters;
    m.id = read_id(j);
    for (const json& p : j["parameters"]) {
      ClientMessage::Assignment a;
      if (!p.is_object() || !p.contains("name") || !p["name"].is_string()) {
        a.error = "setParameters: each parameter needs a string 'name'";
      } else {
        a.name = p["name"].get<std::string>();
        if (p.contains("value")) a.value = p["value"];
      }
      m.assignments.push_back(std::move(a));
    }
    return m;
  }
  if (op == "subscribeParameterUpdates" || op == "unsubscribeParameterUpdates") {
    const bool subscribe = op == "subscribeParameterUpdates";
    m.op = subscribe ? Op::subscribe_parameter_updates : Op::unsubscribe_parameter_updates;
    read_names(j, subscribe ? "subscribeParameterUpdates" : "unsubscribeParameterUpdates", m);
    return m;
  }
  if (op == "advertise" || op == "unadvertise" || op == "subscribeConnectionGraph" ||
      op == "unsubscribeConnectionGraph" || op == "fetchAsset") {
    return refused("op '" + op + "' is not supported (capabilities: parameters, parametersSubscribe)");
  }
  return refused("unknown op '" + op + "'");
}

namespace {

json port_topic(const Graph& g, int topic) {
  return topic >= 0 ? json("/" + g.topics[topic].name) : json(nullptr);
}

}  // namespace

json graph_json(const Runtime& runtime, const ServerStats& stats, const std::string& session_id) {
  const Graph& g = runtime.graph();
  const auto counters = runtime.stats();
  json nodes = json::array();
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    const GraphNode& n = g.nodes[i];
    json inputs = json::array(), outputs = json::array(), params = json::array();
    for (std::size_t k = 0; k < n.spec.inputs().size(); ++k) {
      const InputSpec& in = n.spec.inputs()[k];
      inputs.push_back({{"name", in.name},
                        {"type", message_type_name(in.type)},
                        {"topic", port_topic(g, k < n.inputs.size() ? n.inputs[k].topic : -1)}});
    }
    for (std::size_t k = 0; k < n.spec.outputs().size(); ++k) {
      const OutputSpec& out = n.spec.outputs()[k];
      outputs.push_back({{"name", out.name},
                         {"type", message_type_name(out.type)},
                         {"topic", port_topic(g, k < n.output_topics.size() ? n.output_topics[k] : -1)}});
    }
    const auto values = runtime.parameters(n.name);
    for (const ParamSpec& spec : n.spec.params()) {
      auto it = values.find(spec.name);
      // The shared schema, where "path" is the parameter's Foxglove name (/NODE/PARAM) and
      // "value" its current value.
      json e = param_spec_to_json(spec);
      e["path"] = parameter_name(n.name, spec.name);
      e["value"] = it != values.end() ? param_value_to_json(it->second) : json(nullptr);
      params.push_back(std::move(e));
    }
    json c = json::object();
    if (i < counters.size()) {
      c = node_stats_to_json(counters[i]);
    }
    nodes.push_back({{"name", n.name},
                     {"kind", n.kind->descriptor->kind},
                     {"inputs", inputs},
                     {"outputs", outputs},
                     {"params", params},
                     {"counters", c}});
  }
  json topics = json::array();
  for (const Channel& ch : make_channels(g)) {
    topics.push_back({{"name", ch.name}, {"type", message_type_name(ch.type)}, {"channel", ch.id}});
  }
  const LatenessStats late = runtime.lateness();
  return {{"pipeline", g.config.name},
          {"session_id", session_id},
          {"running", runtime.running()},
          {"now_s", time_to_seconds(runtime.now())},
          {"nodes", nodes},
          {"topics", topics},
          {"lateness", {{"mean_s", late.mean_s}, {"max_s", late.max_s}, {"n", late.n}}},
          {"server",
           {{"clients", stats.clients},
            {"clients_total", stats.clients_total},
            {"clients_refused", stats.clients_refused},
            {"messages_sent", stats.messages_sent},
            {"client_drops", stats.client_drops},
            {"handover_drops", stats.handover_drops},
            {"http_requests", stats.http_requests},
            {"connections_refused", stats.connections_refused},
            {"socket_writes", stats.socket_writes},
            {"bytes_sent", stats.bytes_sent},
            {"images_encoded", stats.images_encoded},
            {"image_errors", stats.image_errors},
            {"history_requests", stats.history_requests}}}};
}

}  // namespace tipcast::server::protocol
