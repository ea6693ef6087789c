// Image channels for Foxglove Studio's Image panel: a topic of message type `image` is
// advertised as Foxglove's well-known `foxglove.CompressedImage` (JSON encoding, JSON Schema)
// and each frame sent on it is a PNG, base64 in the JSON text:
//
//   {"timestamp": {"sec": S, "nsec": N}, "frame_id": "NODE", "format": "png",
//    "data": "<base64 PNG>", "t": s, "t_avail": s, "seq": n, "width": W, "height": H}
//
// `timestamp` is the capture time `t` (seconds since the start of the run) as Foxglove's
// time; `t`, `t_avail` and `seq` are those of every other tipcast channel, `width` and
// `height` the frame's size in pixels. Encoding costs far more than any other message (a
// PNG per frame), so the server encodes a frame only when an image channel has a subscriber
// due for one, at a bounded rate per subscriber (ServerOptions::image_rate); image channels
// therefore have `seq` gaps by design.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "tipcast/sdk/message.hpp"

namespace tipcast::server {

/// The schema name image channels are advertised with.
inline constexpr const char* kCompressedImageSchemaName = "foxglove.CompressedImage";

/// Foxglove's CompressedImage as JSON Schema (draft 2020-12): `timestamp` {sec, nsec},
/// `frame_id`, `format`, `data` (a base64 string, `contentEncoding: base64`, which Foxglove
/// clients decode to bytes), plus tipcast's `t`, `t_avail`, `seq`, `width` and `height`.
nlohmann::json compressed_image_schema();

/// The JSON text of one frame on an image channel (the form above), `frame_id` naming the
/// node that publishes it. The PNG is 8-bit grey, through libpng (core/src/png_frames).
/// A negative `t` (a frame stamped before the run started) gives timestamp 0, as the
/// MessageData header's timestamp does; `t` keeps the true value.
///
/// Throws std::invalid_argument, with the reason, when the message is not an image, the
/// image is empty or it is not 8-bit grayscale (CV_8UC1): the caller sends nothing for that
/// frame and counts it. std::runtime_error when libpng fails.
std::string compressed_image_json(const Message& msg, const std::string& frame_id);

}  // namespace tipcast::server
