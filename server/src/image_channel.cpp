#include "image_channel.hpp"

#include <stdexcept>

#include <boost/beast/core/detail/base64.hpp>

#include "png_frames.hpp"
#include "tipcast/time.hpp"
#include "tipcast/sdk/image.hpp"

namespace tipcast::server {

using nlohmann::json;

json compressed_image_schema() {
  const json timestamp = {
      {"type", "object"},
      {"title", "time"},
      {"description", "Timestamp of image: the capture time t, seconds and nanoseconds since the start of the run"},
      {"properties",
       {{"sec", {{"type", "integer"}, {"minimum", 0}}},
        {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}}},
      {"required", {"sec", "nsec"}}};
  json props = {
      {"timestamp", timestamp},
      {"frame_id", {{"type", "string"}, {"description", "Frame of reference: the name of the node that publishes the image"}}},
      {"format", {{"type", "string"}, {"description", "Image format: png (8-bit grayscale)"}}},
      {"data", {{"type", "string"}, {"contentEncoding", "base64"}, {"description", "Compressed image data"}}},
      {"t", {{"type", "number"}, {"description", "tipcast: capture time, s since the start of the run"}}},
      {"t_avail", {{"type", "number"}, {"description", "tipcast: time the frame reached the computer, s"}}},
      {"seq", {{"type", "integer"}, {"description", "tipcast: per-topic sequence number (image channels skip frames by design)"}}},
      {"width", {{"type", "integer"}, {"description", "tipcast: frame width, px"}}},
      {"height", {{"type", "integer"}, {"description", "tipcast: frame height, px"}}}};
  json required = json::array();
  for (const auto& [key, value] : props.items()) required.push_back(key);
  return {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
          {"title", kCompressedImageSchemaName},
          {"description", "A compressed image (Foxglove's CompressedImage) with tipcast's message fields"},
          {"type", "object"},
          {"properties", std::move(props)},
          {"required", std::move(required)}};
}

std::string compressed_image_json(const Message& msg, const std::string& frame_id) {
  if (msg.type() != MessageType::image) {
    throw std::invalid_argument("not an image message (type " + std::string(message_type_name(msg.type())) + ")");
  }
  const cv::Mat& mat = msg.as<Image>().mat();
  std::vector<unsigned char> png;
  try {
    png = png_frames::encode_gray(mat);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("image ") + std::to_string(mat.cols) + "x" + std::to_string(mat.rows) +
                                " cannot be sent: " + e.what());
  }
  const Time t = msg.t < 0 ? Time{0} : msg.t;
  const json head = {{"timestamp", {{"sec", t / kNanosPerSecond}, {"nsec", t % kNanosPerSecond}}},
                     {"frame_id", frame_id},
                     {"format", "png"},
                     {"t", time_to_seconds(msg.t)},
                     {"t_avail", time_to_seconds(msg.t_avail)},
                     {"seq", msg.seq},
                     {"width", mat.cols},
                     {"height", mat.rows}};
  // The head's text with "data" appended in place: base64 needs no JSON escaping, and the
  // encoded PNG (hundreds of kB for a webcam frame) is written once, not copied by dump().
  std::string out = head.dump();
  out.pop_back();  // '}'
  out += ",\"data\":\"";
  namespace b64 = boost::beast::detail::base64;
  const std::size_t at = out.size();
  out.resize(at + b64::encoded_size(png.size()));
  out.resize(at + b64::encode(out.data() + at, png.data(), png.size()));
  out += "\"}";
  return out;
}

}  // namespace tipcast::server
