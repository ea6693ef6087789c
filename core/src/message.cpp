#include "tipcast/message.hpp"

#include <array>
#include <cmath>

namespace tipcast {

namespace {
constexpr std::array<std::string_view, kMessageTypeCount + 1> kTypeNames = {
    "scalar", "vector3", "count", "image", "truth", "estimate", "prediction", "event", "any"};

bool finite(double v) { return std::isfinite(v); }
}  // namespace

const std::string& Event::str() const {
  static const std::string empty;
  return text ? *text : empty;
}

std::string_view message_type_name(MessageType type) { return kTypeNames.at(static_cast<std::size_t>(type)); }

std::optional<MessageType> message_type_from_name(std::string_view name) {
  for (std::size_t i = 0; i < kTypeNames.size(); ++i) {
    if (kTypeNames[i] == name) return static_cast<MessageType>(i);
  }
  return std::nullopt;
}

bool payload_is_finite(const Payload& payload) {
  struct Visitor {
    bool operator()(const Scalar& p) const { return finite(p.value); }
    bool operator()(const Vector3& p) const { return finite(p.x) && finite(p.y) && finite(p.z); }
    bool operator()(const Count&) const { return true; }
    bool operator()(const Image&) const { return true; }
    bool operator()(const Truth& p) const {
      return finite(p.tip_w) && finite(p.tip_w_dot) && finite(p.tip_w_ddot) && finite(p.base_d) &&
             finite(p.base_v) && finite(p.base_a);
    }
    bool operator()(const Estimate& p) const { return finite(p.value) && finite(p.rate) && finite(p.variance); }
    bool operator()(const Prediction& p) const { return finite(p.value) && finite(p.variance); }
    bool operator()(const Event&) const { return true; }
  };
  return std::visit(Visitor{}, payload);
}

Event make_event(std::string text) { return Event{std::make_shared<const std::string>(std::move(text))}; }

}  // namespace tipcast
