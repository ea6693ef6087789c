// The numeric fields of each payload type, described once (host side: the runtime, the
// recorder, the replay and the server iterate this table instead of naming fields).
//
// For every message type with numeric fields (scalar, vector3, count, truth, estimate,
// prediction) payload_fields(type) lists its fields in CSV column order (after `t`), each
// with its name (the CSV column and the JSON key), its kind and where it lives in the payload
// struct, which read() and write() use:
//
//   for (const PayloadField& f : payload_fields(msg.type())) {
//     if (f.kind == FieldKind::real) use(f.name, f.read_real(msg.payload));
//   }
//
// kind    C++ type      CSV text        JSON                 payload_is_finite
// real    double        format_double   number               checked
// time    Time (ns)     format_time     number, in seconds   not checked (an integer)
// integer std::int64_t  decimal         integer              not checked
//
// Images and events have no numeric fields (an empty list): their columns (`t_avail`,
// `file`; `text`) are the codec's own. A field's readers and writers must only be given a
// payload of the field's type (they do not check it). They are inline and cost a load or a
// store: the server's history and payload_is_finite run them for every message.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>

#include "tipcast/sdk/message.hpp"

namespace tipcast {

enum class FieldKind : std::uint8_t {
  real,     ///< a double
  time,     ///< a Time (integer nanoseconds), shown in seconds
  integer,  ///< a std::int64_t
};

/// The address of the payload struct a Payload holds.
inline const void* payload_address(const Payload& p) {
  return std::visit([](const auto& alternative) -> const void* { return &alternative; }, p);
}
inline void* payload_address(Payload& p) {
  return std::visit([](auto& alternative) -> void* { return &alternative; }, p);
}

struct PayloadField {
  std::string_view name;  ///< CSV column and JSON key
  FieldKind kind = FieldKind::real;
  std::size_t offset = 0;  ///< of the field in its payload struct (offsetof)

  /// kind real.
  double read_real(const Payload& p) const { return load<double>(p); }
  void write_real(Payload& p, double v) const { store(p, v); }
  /// kinds time and integer (a Time is its nanoseconds).
  std::int64_t read_integer(const Payload& p) const { return load<std::int64_t>(p); }
  void write_integer(Payload& p, std::int64_t v) const { store(p, v); }

  /// The value as a double: real as is, time in seconds, integer converted.
  double read_double(const Payload& p) const {
    switch (kind) {
      case FieldKind::real: return read_real(p);
      case FieldKind::time: return time_to_seconds(read_integer(p));
      case FieldKind::integer: break;
    }
    return static_cast<double>(read_integer(p));
  }

 private:
  template <class T>
  T load(const Payload& p) const {
    T v;
    std::memcpy(&v, static_cast<const unsigned char*>(payload_address(p)) + offset, sizeof v);
    return v;
  }
  template <class T>
  void store(Payload& p, T v) const {
    std::memcpy(static_cast<unsigned char*>(payload_address(p)) + offset, &v, sizeof v);
  }
};

/// The most fields any payload type has.
inline constexpr std::size_t kMaxPayloadFields = 6;

/// The numeric fields of a type, in CSV column order; empty for image, event and any.
std::span<const PayloadField> payload_fields(MessageType type);

/// True for the types with numeric fields.
inline bool has_payload_fields(MessageType type) { return !payload_fields(type).empty(); }

/// A payload of the type with every field zero (event: no text, image: no frame). Throws
/// std::invalid_argument for `any`.
Payload default_payload(MessageType type);

}  // namespace tipcast
