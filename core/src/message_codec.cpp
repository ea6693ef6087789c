#include "tipcast/message_codec.hpp"

#include <array>
#include <charconv>
#include <stdexcept>

namespace tipcast {

namespace {

using Columns = std::span<const std::string_view>;

constexpr std::string_view kScalarCols[] = {"t", "value"};
constexpr std::string_view kVector3Cols[] = {"t", "x", "y", "z"};
constexpr std::string_view kCountCols[] = {"t", "count"};
constexpr std::string_view kImageCols[] = {"t", "t_avail", "file"};
constexpr std::string_view kTruthCols[] = {"t", "tip_w", "tip_w_dot", "tip_w_ddot", "base_d", "base_v", "base_a"};
constexpr std::string_view kEstimateCols[] = {"t", "value", "rate", "variance"};
constexpr std::string_view kPredictionCols[] = {"t", "t_target", "value", "variance"};
constexpr std::string_view kEventCols[] = {"t", "text"};

void put(std::string& out, double v) {
  out += ',';
  out += format_double(v);
}
void put_time(std::string& out, Time t) {
  out += ',';
  out += format_time(t);
}

double parse_double(std::string_view text, std::string_view column) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  // from_chars does not accept a leading '+'; tolerate it for hand-written files.
  const char* begin = (!text.empty() && text[0] == '+') ? text.data() + 1 : text.data();
  auto [ptr, ec] = std::from_chars(begin, end, v);
  if (ec != std::errc() || ptr != end || text.empty()) {
    throw std::invalid_argument("column '" + std::string(column) + "': '" + std::string(text) + "' is not a number");
  }
  return v;
}

std::int64_t parse_int(std::string_view text, std::string_view column) {
  std::int64_t v = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || ptr != end || text.empty()) {
    throw std::invalid_argument("column '" + std::string(column) + "': '" + std::string(text) +
                                "' is not an integer");
  }
  return v;
}

Time parse_time_field(std::string_view text, std::string_view column) {
  auto t = parse_time(text);
  if (!t) throw std::invalid_argument("column '" + std::string(column) + "': '" + std::string(text) + "' is not a time");
  return *t;
}

nlohmann::json number_schema() { return {{"type", "number"}}; }

}  // namespace

std::string format_double(double value) {
  std::array<char, 32> buf{};
  auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  (void)ec;  // 32 characters always suffice for the shortest form of a double
  return std::string(buf.data(), ptr);
}

Columns csv_columns(MessageType type) {
  switch (type) {
    case MessageType::scalar: return kScalarCols;
    case MessageType::vector3: return kVector3Cols;
    case MessageType::count: return kCountCols;
    case MessageType::image: return kImageCols;
    case MessageType::truth: return kTruthCols;
    case MessageType::estimate: return kEstimateCols;
    case MessageType::prediction: return kPredictionCols;
    case MessageType::event: return kEventCols;
    case MessageType::any: break;
  }
  throw std::invalid_argument("type 'any' has no CSV columns");
}

void append_csv_row(const Message& msg, std::string& out, const ImageWriter& write_image) {
  out += format_time(msg.t);
  struct Visitor {
    std::string& out;
    const Message& msg;
    const ImageWriter& write_image;
    void operator()(const Scalar& p) const { put(out, p.value); }
    void operator()(const Vector3& p) const {
      put(out, p.x);
      put(out, p.y);
      put(out, p.z);
    }
    void operator()(const Count& p) const {
      out += ',';
      out += std::to_string(p.count);
    }
    void operator()(const Image& p) const {
      put_time(out, msg.t_avail);
      out += ',';
      if (!write_image) throw std::logic_error("image row without an image writer");
      out += write_image(p);
    }
    void operator()(const Truth& p) const {
      for (double v : {p.tip_w, p.tip_w_dot, p.tip_w_ddot, p.base_d, p.base_v, p.base_a}) put(out, v);
    }
    void operator()(const Estimate& p) const {
      put(out, p.value);
      put(out, p.rate);
      put(out, p.variance);
    }
    void operator()(const Prediction& p) const {
      put_time(out, p.t_target);
      put(out, p.value);
      put(out, p.variance);
    }
    void operator()(const Event& p) const {
      out += ",\"";
      for (char c : p.str()) {
        if (c == '"') {
          out += "\"\"";
        } else if (c == '\n' || c == '\r') {
          out += ' ';  // rows are lines: keep event text on one
        } else {
          out += c;
        }
      }
      out += '"';
    }
  };
  std::visit(Visitor{out, msg, write_image}, msg.payload);
}

Message parse_csv_row(MessageType type, std::span<const std::string_view> f, const ImageReader& read_image) {
  const auto cols = csv_columns(type);
  if (f.size() < cols.size()) {
    throw std::invalid_argument("expected " + std::to_string(cols.size()) + " columns, found " +
                                std::to_string(f.size()));
  }
  Message m;
  m.t = parse_time_field(f[0], "t");
  m.t_avail = m.t;
  auto d = [&](std::size_t i) { return parse_double(f[i], cols[i]); };
  switch (type) {
    case MessageType::scalar: m.payload = Scalar{d(1)}; break;
    case MessageType::vector3: m.payload = Vector3{d(1), d(2), d(3)}; break;
    case MessageType::count: m.payload = Count{parse_int(f[1], "count")}; break;
    case MessageType::image: {
      m.t_avail = parse_time_field(f[1], "t_avail");
      if (m.t_avail < m.t) throw std::invalid_argument("column 't_avail' is earlier than 't'");
      if (!read_image) throw std::invalid_argument("image row without an image reader");
      m.payload = read_image(f[2]);
      break;
    }
    case MessageType::truth: m.payload = Truth{d(1), d(2), d(3), d(4), d(5), d(6)}; break;
    case MessageType::estimate: m.payload = Estimate{d(1), d(2), d(3)}; break;
    case MessageType::prediction:
      m.payload = Prediction{parse_time_field(f[1], "t_target"), d(2), d(3)};
      break;
    case MessageType::event: m.payload = make_event(std::string(f[1])); break;
    case MessageType::any: throw std::invalid_argument("type 'any' cannot be parsed");
  }
  return m;
}

nlohmann::json message_to_json(const Message& msg) {
  nlohmann::json j = nlohmann::json::object();
  assign_message_json(msg, j);
  return j;
}

void assign_message_json(const Message& msg, nlohmann::json& j) {
  j["t"] = time_to_seconds(msg.t);
  j["t_avail"] = time_to_seconds(msg.t_avail);
  j["seq"] = msg.seq;
  struct Visitor {
    nlohmann::json& j;
    void operator()(const Scalar& p) const { j["value"] = p.value; }
    void operator()(const Vector3& p) const {
      j["x"] = p.x;
      j["y"] = p.y;
      j["z"] = p.z;
    }
    void operator()(const Count& p) const { j["count"] = p.count; }
    void operator()(const Image& p) const {
      j["width"] = p.mat.cols;
      j["height"] = p.mat.rows;
    }
    void operator()(const Truth& p) const {
      j["tip_w"] = p.tip_w;
      j["tip_w_dot"] = p.tip_w_dot;
      j["tip_w_ddot"] = p.tip_w_ddot;
      j["base_d"] = p.base_d;
      j["base_v"] = p.base_v;
      j["base_a"] = p.base_a;
    }
    void operator()(const Estimate& p) const {
      j["value"] = p.value;
      j["rate"] = p.rate;
      j["variance"] = p.variance;
    }
    void operator()(const Prediction& p) const {
      j["t_target"] = time_to_seconds(p.t_target);
      j["value"] = p.value;
      j["variance"] = p.variance;
    }
    void operator()(const Event& p) const { j["text"] = p.str(); }
  };
  std::visit(Visitor{j}, msg.payload);
}

nlohmann::json message_json_schema(MessageType type) {
  nlohmann::json props = {{"t", number_schema()}, {"t_avail", number_schema()}, {"seq", {{"type", "integer"}}}};
  std::vector<std::string> fields;
  switch (type) {
    case MessageType::count: props["count"] = {{"type", "integer"}}; break;
    case MessageType::image:
      props["width"] = {{"type", "integer"}};
      props["height"] = {{"type", "integer"}};
      break;
    case MessageType::event: props["text"] = {{"type", "string"}}; break;
    case MessageType::prediction:
      props["t_target"] = number_schema();
      props["value"] = number_schema();
      props["variance"] = number_schema();
      break;
    case MessageType::any: throw std::invalid_argument("type 'any' has no schema");
    default:
      for (std::size_t i = 1; i < csv_columns(type).size(); ++i) props[std::string(csv_columns(type)[i])] = number_schema();
  }
  nlohmann::json required = nlohmann::json::array();
  for (auto& [k, v] : props.items()) required.push_back(k);
  return {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
          {"title", std::string(message_type_name(type))},
          {"type", "object"},
          {"properties", props},
          {"required", required}};
}

}  // namespace tipcast
