#include "tipcast/payload_fields.hpp"

#include <cstddef>
#include <iterator>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace tipcast {

namespace {

// A row of the table: the member pointer checks the field's C++ type (double for real,
// std::int64_t for time and integer), offsetof gives where it is.
template <class P>
constexpr PayloadField real(std::string_view name, double P::*, std::size_t offset) {
  return {name, FieldKind::real, offset};
}
template <class P>
constexpr PayloadField whole(std::string_view name, FieldKind kind, std::int64_t P::*, std::size_t offset) {
  return {name, kind, offset};
}
#define TIPCAST_REAL(P, member, name) real<P>(name, &P::member, offsetof(P, member))
#define TIPCAST_WHOLE(P, member, name, kind) whole<P>(name, kind, &P::member, offsetof(P, member))

static_assert(std::is_same_v<Time, std::int64_t>, "time fields are read as their integer nanoseconds");
static_assert(std::is_standard_layout_v<Scalar> && std::is_standard_layout_v<Vector3> && std::is_standard_layout_v<Count> &&
                  std::is_standard_layout_v<Truth> && std::is_standard_layout_v<Estimate> &&
                  std::is_standard_layout_v<Prediction>,
              "offsetof needs standard layout");

// The one place that names the payloads' fields. A field added to a payload struct needs its
// row here: the size checks below fail until it has one.
constexpr PayloadField kScalar[] = {TIPCAST_REAL(Scalar, value, "value")};
constexpr PayloadField kVector3[] = {TIPCAST_REAL(Vector3, x, "x"), TIPCAST_REAL(Vector3, y, "y"),
                                     TIPCAST_REAL(Vector3, z, "z")};
constexpr PayloadField kCount[] = {TIPCAST_WHOLE(Count, count, "count", FieldKind::integer)};
constexpr PayloadField kTruth[] = {TIPCAST_REAL(Truth, tip_w, "tip_w"),       TIPCAST_REAL(Truth, tip_w_dot, "tip_w_dot"),
                                   TIPCAST_REAL(Truth, tip_w_ddot, "tip_w_ddot"), TIPCAST_REAL(Truth, base_d, "base_d"),
                                   TIPCAST_REAL(Truth, base_v, "base_v"),     TIPCAST_REAL(Truth, base_a, "base_a")};
constexpr PayloadField kEstimate[] = {TIPCAST_REAL(Estimate, value, "value"), TIPCAST_REAL(Estimate, rate, "rate"),
                                      TIPCAST_REAL(Estimate, variance, "variance")};
constexpr PayloadField kPrediction[] = {TIPCAST_WHOLE(Prediction, t_target, "t_target", FieldKind::time),
                                        TIPCAST_REAL(Prediction, value, "value"),
                                        TIPCAST_REAL(Prediction, variance, "variance")};
#undef TIPCAST_REAL
#undef TIPCAST_WHOLE

static_assert(sizeof(Scalar) == std::size(kScalar) * sizeof(double));
static_assert(sizeof(Vector3) == std::size(kVector3) * sizeof(double));
static_assert(sizeof(Count) == std::size(kCount) * sizeof(std::int64_t));
static_assert(sizeof(Truth) == std::size(kTruth) * sizeof(double));
static_assert(sizeof(Estimate) == std::size(kEstimate) * sizeof(double));
static_assert(sizeof(Prediction) == sizeof(Time) + 2 * sizeof(double) && std::size(kPrediction) == 3);
static_assert(std::size(kTruth) <= kMaxPayloadFields && std::size(kVector3) <= kMaxPayloadFields &&
              std::size(kEstimate) <= kMaxPayloadFields && std::size(kPrediction) <= kMaxPayloadFields);

template <std::size_t... I>
Payload make_default(std::size_t index, std::index_sequence<I...>) {
  Payload p;
  ((index == I ? (p.emplace<I>(), true) : false) || ...);
  return p;
}

}  // namespace

std::span<const PayloadField> payload_fields(MessageType type) {
  switch (type) {
    case MessageType::scalar: return kScalar;
    case MessageType::vector3: return kVector3;
    case MessageType::count: return kCount;
    case MessageType::truth: return kTruth;
    case MessageType::estimate: return kEstimate;
    case MessageType::prediction: return kPrediction;
    case MessageType::image:
    case MessageType::event:
    case MessageType::any: break;
  }
  return {};
}

Payload default_payload(MessageType type) {
  if (type == MessageType::any) throw std::invalid_argument("type 'any' has no payload");
  return make_default(static_cast<std::size_t>(type), std::make_index_sequence<kMessageTypeCount>{});
}

}  // namespace tipcast
