#include "tipcast/sdk/message.hpp"

#include <array>
#include <cmath>

#include <opencv2/core/mat.hpp>

#include "tipcast/payload_fields.hpp"

namespace tipcast {

namespace {
constexpr std::array<std::string_view, kMessageTypeCount + 1> kTypeNames = {
    "scalar", "vector3", "count", "image", "truth", "estimate", "prediction", "event", "any"};
}  // namespace

const std::string& Event::str() const {
  static const std::string empty;
  return text ? *text : empty;
}

const cv::Mat& Image::mat() const {
  static const cv::Mat empty;
  return frame ? *frame : empty;
}

std::string_view message_type_name(MessageType type) { return kTypeNames.at(static_cast<std::size_t>(type)); }

std::optional<MessageType> message_type_from_name(std::string_view name) {
  for (std::size_t i = 0; i < kTypeNames.size(); ++i) {
    if (kTypeNames[i] == name) return static_cast<MessageType>(i);
  }
  return std::nullopt;
}

bool payload_is_finite(const Payload& payload) {
  for (const PayloadField& f : payload_fields(static_cast<MessageType>(payload.index()))) {
    if (f.kind == FieldKind::real && !std::isfinite(f.read_real(payload))) return false;
  }
  return true;
}

Event make_event(std::string text) { return Event{std::make_shared<const std::string>(std::move(text))}; }

}  // namespace tipcast
