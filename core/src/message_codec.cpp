#include "tipcast/message_codec.hpp"
#include "tipcast/sdk/image.hpp"

#include <array>
#include <charconv>
#include <stdexcept>
#include <vector>

#include "tipcast/payload_fields.hpp"

namespace tipcast {

namespace {

using Columns = std::span<const std::string_view>;

// Images and events have no numeric fields; the other types' columns are `t` and their
// payload_fields().
constexpr std::string_view kImageCols[] = {"t", "t_avail", "file"};
constexpr std::string_view kEventCols[] = {"t", "text"};

/// "t" and the payload_fields() names of each type with numeric fields, built once.
const std::vector<std::string_view>& numeric_columns(MessageType type) {
  static const auto table = [] {
    std::array<std::vector<std::string_view>, kMessageTypeCount> cols;
    for (std::size_t i = 0; i < kMessageTypeCount; ++i) {
      const auto fields = payload_fields(static_cast<MessageType>(i));
      if (fields.empty()) continue;
      cols[i].push_back("t");
      for (const PayloadField& f : fields) cols[i].push_back(f.name);
    }
    return cols;
  }();
  return table[static_cast<std::size_t>(type)];
}

/// j[key] without building a key string when j has it already (the reused object).
nlohmann::json& member(nlohmann::json& j, std::string_view key) {
  const auto it = j.find(key);
  return it != j.end() ? *it : j[std::string(key)];
}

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
  if (type == MessageType::image) return kImageCols;
  if (type == MessageType::event) return kEventCols;
  if (type != MessageType::any) return numeric_columns(type);
  throw std::invalid_argument("type 'any' has no CSV columns");
}

void append_csv_row(const Message& msg, std::string& out, const ImageWriter& write_image) {
  out += format_time(msg.t);
  for (const PayloadField& f : payload_fields(msg.type())) {
    switch (f.kind) {
      case FieldKind::real: put(out, f.read_real(msg.payload)); break;
      case FieldKind::time: put_time(out, f.read_integer(msg.payload)); break;
      case FieldKind::integer:
        out += ',';
        out += std::to_string(f.read_integer(msg.payload));
        break;
    }
  }
  if (const Image* image = std::get_if<Image>(&msg.payload)) {
    put_time(out, msg.t_avail);
    out += ',';
    if (!write_image) throw std::logic_error("image row without an image writer");
    out += write_image(*image);
  } else if (const Event* event = std::get_if<Event>(&msg.payload)) {
    out += ",\"";
    for (char c : event->str()) {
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
  if (const auto fields = payload_fields(type); !fields.empty()) {
    m.payload = default_payload(type);
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const PayloadField& field = fields[i];
      const std::string_view text = f[i + 1];
      switch (field.kind) {
        case FieldKind::real: field.write_real(m.payload, parse_double(text, field.name)); break;
        case FieldKind::time: field.write_integer(m.payload, parse_time_field(text, field.name)); break;
        case FieldKind::integer: field.write_integer(m.payload, parse_int(text, field.name)); break;
      }
    }
    return m;
  }
  switch (type) {
    case MessageType::image: {
      m.t_avail = parse_time_field(f[1], "t_avail");
      if (m.t_avail < m.t) throw std::invalid_argument("column 't_avail' is earlier than 't'");
      if (!read_image) throw std::invalid_argument("image row without an image reader");
      m.payload = read_image(f[2]);
      break;
    }
    case MessageType::event: m.payload = make_event(std::string(f[1])); break;
    default: throw std::invalid_argument("type 'any' cannot be parsed");
  }
  return m;
}

nlohmann::json message_to_json(const Message& msg) {
  nlohmann::json j = nlohmann::json::object();
  assign_message_json(msg, j);
  return j;
}

void assign_message_json(const Message& msg, nlohmann::json& j) {
  member(j, "t") = time_to_seconds(msg.t);
  member(j, "t_avail") = time_to_seconds(msg.t_avail);
  member(j, "seq") = msg.seq;
  for (const PayloadField& f : payload_fields(msg.type())) {
    nlohmann::json& v = member(j, f.name);
    switch (f.kind) {
      case FieldKind::real: v = f.read_real(msg.payload); break;
      case FieldKind::time: v = time_to_seconds(f.read_integer(msg.payload)); break;
      case FieldKind::integer: v = f.read_integer(msg.payload); break;
    }
  }
  if (const Image* image = std::get_if<Image>(&msg.payload)) {
    member(j, "width") = image->mat().cols;
    member(j, "height") = image->mat().rows;
  } else if (const Event* event = std::get_if<Event>(&msg.payload)) {
    member(j, "text") = event->str();
  }
}

nlohmann::json message_json_schema(MessageType type) {
  nlohmann::json props = {{"t", number_schema()}, {"t_avail", number_schema()}, {"seq", {{"type", "integer"}}}};
  for (const PayloadField& f : payload_fields(type)) {
    props[std::string(f.name)] = f.kind == FieldKind::integer ? nlohmann::json{{"type", "integer"}} : number_schema();
  }
  switch (type) {
    case MessageType::image:
      props["width"] = {{"type", "integer"}};
      props["height"] = {{"type", "integer"}};
      break;
    case MessageType::event: props["text"] = {{"type", "string"}}; break;
    case MessageType::any: throw std::invalid_argument("type 'any' has no schema");
    default: break;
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
