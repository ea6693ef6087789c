// tipcast messages: timestamped, typed, immutable once published.
//
// A Message is a small value: its timestamps, a sequence number and a payload held in a
// std::variant. Fixed-size payloads (scalar, vector3, ...) live inside the variant, so
// passing a message never touches the heap. The two variable-size payloads share their
// data between readers instead of copying it: an Image holds a shared, immutable
// cv::Mat and an Event a shared, immutable string. This header does not include OpenCV:
// a node that makes or reads images includes tipcast/sdk/image.hpp.
//
// Every payload type knows its CSV columns and its JSON form (message_codec.hpp), so the
// recorder, the replay node and the server need no per-type code of their own.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>

#include "tipcast/time.hpp"

namespace cv {
class Mat;
}  // namespace cv

namespace tipcast {

/// One number, e.g. a voltage (V) or a displacement (m).
struct Scalar {
  double value = 0.0;
};

/// Three numbers, e.g. the raw accelerometer voltages of the x, y and z axes.
struct Vector3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

/// An integer count, e.g. an encoder count.
struct Count {
  std::int64_t count = 0;
};

/// An 8-bit grayscale image. The pixels are shared, never copied, between readers; a
/// publisher must not write to them after publishing. Made with make_image() and read
/// with mat(), both in tipcast/sdk/image.hpp.
struct Image {
  std::shared_ptr<const cv::Mat> frame;
  /// The pixels (an empty cv::Mat when there is no frame).
  const cv::Mat& mat() const;
};

/// Ground truth of the simulated rig: tip deflection w relative to the base and its
/// rates (m, m/s, m/s^2), the platform's position, velocity and acceleration.
struct Truth {
  double tip_w = 0.0, tip_w_dot = 0.0, tip_w_ddot = 0.0;
  double base_d = 0.0, base_v = 0.0, base_a = 0.0;
};

/// A state estimate: value, its rate of change and the value's variance.
struct Estimate {
  double value = 0.0, rate = 0.0, variance = 0.0;
};

/// A prediction made at `t` of the value at `t_target`.
struct Prediction {
  Time t_target = 0;
  double value = 0.0, variance = 0.0;
};

/// A line of text: a parameter change, a fault, a mode switch.
struct Event {
  std::shared_ptr<const std::string> text;
  const std::string& str() const;
};

/// The payload alternatives, in the order of MessageType.
using Payload = std::variant<Scalar, Vector3, Count, Image, Truth, Estimate, Prediction, Event>;

/// The message types. `any` is only used by input ports that accept every type.
enum class MessageType : std::uint8_t {
  scalar,
  vector3,
  count,
  image,
  truth,
  estimate,
  prediction,
  event,
  any,
};

constexpr std::size_t kMessageTypeCount = std::variant_size_v<Payload>;

/// "scalar", "vector3", ... (the type names of docs/recording-format.md#csv-columns-by-message-type).
std::string_view message_type_name(MessageType type);
std::optional<MessageType> message_type_from_name(std::string_view name);

/// The type of a payload struct, found by its place in Payload (no payload is built, so
/// this works for Image and Event too, which are not literal types).
template <class T, std::size_t I = 0>
constexpr MessageType message_type_of() {
  static_assert(I < kMessageTypeCount, "message_type_of: not a payload type");
  if constexpr (I < kMessageTypeCount) {
    if constexpr (std::is_same_v<T, std::variant_alternative_t<I, Payload>>) {
      return static_cast<MessageType>(I);
    } else {
      return message_type_of<T, I + 1>();
    }
  }
  return MessageType::any;
}

struct Message {
  Time t = 0;             ///< when the quantity was true (capture time)
  Time t_avail = 0;       ///< when it reached the computer; delivery time
  std::uint64_t seq = 0;  ///< per-topic sequence number, set at publication
  Payload payload;

  MessageType type() const { return static_cast<MessageType>(payload.index()); }
  template <class T>
  const T& as() const {
    return std::get<T>(payload);
  }
};

/// True when every floating-point field of the payload is finite. Images and events
/// have no numeric fields to check.
bool payload_is_finite(const Payload& payload);

/// Makes an event payload from text.
Event make_event(std::string text);

}  // namespace tipcast
