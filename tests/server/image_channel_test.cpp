// Image channels (server/src/image_channel.cpp, protocol::advertise): Foxglove's
// CompressedImage schema, frames that decode back to the very pixels they were made from
// (base64 through Boost.Archive's decoder, not the encoder's own, then PNG through
// png_frames::read_gray), their timestamps, and a bad image refused with its reason.
#include <algorithm>
#include <cstdint>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/archive/iterators/binary_from_base64.hpp>
#include <boost/archive/iterators/transform_width.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "../../core/src/png_frames.hpp"
#include "../../server/src/image_channel.hpp"
#include "../../server/src/protocol.hpp"
#include "tipcast/message_codec.hpp"
#include "tipcast/sdk/image.hpp"

namespace {

using nlohmann::json;
using tipcast::Image;
using tipcast::Message;
using tipcast::MessageType;
namespace server = tipcast::server;

/// Base64 text to bytes, with '=' padding (an independent decoder: Boost.Archive's).
std::vector<unsigned char> base64_decode(const std::string& text) {
  namespace it = boost::archive::iterators;
  using Decoder = it::transform_width<it::binary_from_base64<std::string::const_iterator>, 8, 6>;
  const std::size_t pad = text.size() - text.find_last_not_of('=') - 1;
  std::vector<unsigned char> out(Decoder(text.begin()), Decoder(text.end()));
  out.resize(text.size() / 4 * 3 - pad);
  return out;
}

/// A frame like the rig camera's: dark noisy background, a bright spot. Fixed seed.
cv::Mat test_frame(int rows, int cols, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> noise(0, 40);
  cv::Mat m(rows, cols, CV_8UC1);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) m.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(noise(rng));
  }
  m.at<std::uint8_t>(rows / 2, cols / 3) = 255;
  return m;
}

Message image_message(cv::Mat mat, tipcast::Time t, tipcast::Time t_avail, std::uint64_t seq) {
  Message m;
  m.t = t;
  m.t_avail = t_avail;
  m.seq = seq;
  m.payload = tipcast::make_image(std::move(mat));
  return m;
}

bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

TEST(ImageChannel, SchemaIsFoxgloveCompressedImageWithTipcastFields) {
  const json s = server::compressed_image_schema();
  EXPECT_EQ(s["title"], "foxglove.CompressedImage");
  EXPECT_EQ(s["type"], "object");
  const json& p = s["properties"];
  EXPECT_EQ(p["timestamp"]["type"], "object");
  EXPECT_EQ(p["timestamp"]["properties"]["sec"]["type"], "integer");
  EXPECT_EQ(p["timestamp"]["properties"]["nsec"]["type"], "integer");
  EXPECT_EQ(p["timestamp"]["properties"]["nsec"]["maximum"], 999999999);
  EXPECT_EQ(p["frame_id"]["type"], "string");
  EXPECT_EQ(p["format"]["type"], "string");
  EXPECT_EQ(p["data"]["type"], "string");
  EXPECT_EQ(p["data"]["contentEncoding"], "base64");
  for (const char* k : {"t", "t_avail"}) EXPECT_EQ(p[k]["type"], "number") << k;
  for (const char* k : {"seq", "width", "height"}) EXPECT_EQ(p[k]["type"], "integer") << k;
  // Every field is required, and every field has its description.
  const auto required = s["required"].get<std::vector<std::string>>();
  for (const auto& [key, value] : p.items()) {
    EXPECT_NE(std::find(required.begin(), required.end(), key), required.end()) << key;
    EXPECT_FALSE(value.value("description", "").empty()) << key;
  }
  EXPECT_EQ(required.size(), 9u);
}

TEST(ImageChannel, FrameRoundTripsThroughBase64AndPngToTheSamePixels) {
  const cv::Mat frame = test_frame(64, 430, 7);  // the rig camera's default size
  const Message msg = image_message(frame, 3'250'000'017, 3'347'000'000, 42);
  const json j = json::parse(server::compressed_image_json(msg, "rig"));
  EXPECT_EQ(j["frame_id"], "rig");
  EXPECT_EQ(j["format"], "png");
  EXPECT_EQ(j["width"], 430);
  EXPECT_EQ(j["height"], 64);
  EXPECT_EQ(j["seq"], 42);
  EXPECT_DOUBLE_EQ(j["t"].get<double>(), 3.250000017);
  EXPECT_DOUBLE_EQ(j["t_avail"].get<double>(), 3.347);
  EXPECT_EQ(j["timestamp"]["sec"], 3);
  EXPECT_EQ(j["timestamp"]["nsec"], 250000017);
  const auto png = base64_decode(j["data"].get<std::string>());
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');  // the PNG signature: \x89 P N G
  const cv::Mat back = tipcast::png_frames::read_gray(png, "data");
  EXPECT_TRUE(same_pixels(back, frame));
  // Every key of the message is in the schema, and every required key in the message.
  const json schema = server::compressed_image_schema();
  for (const auto& [key, value] : j.items()) EXPECT_TRUE(schema["properties"].contains(key)) << key;
  for (const auto& key : schema["required"]) EXPECT_TRUE(j.contains(key.get<std::string>())) << key;
}

TEST(ImageChannel, RoiWithRowStrideAndOddSizesRoundTrip) {
  // A view into a larger frame (row step != width) and sizes whose PNG length is not a
  // multiple of 3 exercise the stride and the base64 padding.
  const cv::Mat big = test_frame(50, 71, 3);
  ASSERT_FALSE(big(cv::Rect(5, 3, 17, 11)).isContinuous());
  for (const cv::Rect roi : {cv::Rect(5, 3, 17, 11), cv::Rect(0, 0, 1, 1), cv::Rect(1, 2, 70, 48)}) {
    const cv::Mat view = big(roi);
    const json j = json::parse(server::compressed_image_json(image_message(view, 0, 0, 0), "cam"));
    EXPECT_TRUE(same_pixels(tipcast::png_frames::read_gray(base64_decode(j["data"].get<std::string>()), "data"), view))
        << roi;
  }
}

TEST(ImageChannel, IncompressibleWebcamSizedFrameRoundTrips) {
  // Uniform 0..255 noise at the webcam's 640 x 480: deflate cannot shorten it, so the PNG
  // is larger than the pixels (stored blocks, many IDAT chunks).
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> any(0, 255);
  cv::Mat frame(480, 640, CV_8UC1);
  for (auto it = frame.begin<std::uint8_t>(); it != frame.end<std::uint8_t>(); ++it) *it = static_cast<std::uint8_t>(any(rng));
  const auto png = tipcast::png_frames::encode_gray(frame);
  EXPECT_GT(png.size(), frame.total());
  const json j = json::parse(server::compressed_image_json(image_message(frame, 0, 0, 0), "webcam"));
  EXPECT_TRUE(same_pixels(tipcast::png_frames::read_gray(base64_decode(j["data"].get<std::string>()), "data"), frame));
}

TEST(ImageChannel, TimestampSplitsCaptureTimeIntoSecondsAndNanoseconds) {
  const cv::Mat frame = test_frame(8, 8, 1);
  struct Case {
    tipcast::Time t;
    std::int64_t sec, nsec;
  };
  for (const Case c : {Case{0, 0, 0}, Case{999'999'999, 0, 999'999'999}, Case{1'000'000'000, 1, 0},
                       Case{86'400'000'000'001, 86'400, 1},
                       // Before the run's start: 0, as the MessageData header's timestamp.
                       Case{-5'000'000, 0, 0}}) {
    const json j = json::parse(server::compressed_image_json(image_message(frame, c.t, c.t, 1), "rig"));
    EXPECT_EQ(j["timestamp"]["sec"], c.sec) << c.t;
    EXPECT_EQ(j["timestamp"]["nsec"], c.nsec) << c.t;
    EXPECT_DOUBLE_EQ(j["t"].get<double>(), tipcast::time_to_seconds(c.t)) << c.t;
  }
}

TEST(ImageChannel, FrameIdIsEscapedJson) {
  const json j = json::parse(server::compressed_image_json(image_message(test_frame(8, 8, 2), 0, 0, 0), "a\"b\\c"));
  EXPECT_EQ(j["frame_id"], "a\"b\\c");
}

TEST(ImageChannel, BadImageIsRefusedWithItsReason) {
  const auto reason = [](const Message& m) {
    try {
      server::compressed_image_json(m, "rig");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no exception)");
  };
  EXPECT_EQ(reason(image_message(cv::Mat(), 0, 0, 0)), "image 0x0 cannot be sent: empty frame");
  EXPECT_EQ(reason(image_message(cv::Mat(4, 6, CV_16UC1, cv::Scalar(1)), 0, 0, 0)),
            "image 6x4 cannot be sent: frame is not 8-bit grayscale");
  EXPECT_EQ(reason(image_message(cv::Mat(4, 6, CV_8UC3, cv::Scalar(1, 2, 3)), 0, 0, 0)),
            "image 6x4 cannot be sent: frame is not 8-bit grayscale");
  Message scalar;
  scalar.payload = tipcast::Scalar{1.0};
  EXPECT_EQ(reason(scalar), "not an image message (type scalar)");
}

TEST(ImageChannel, EncodeGrayRoundTripsAndRefusesBadFrames) {
  const cv::Mat frame = test_frame(20, 30, 9);
  EXPECT_TRUE(same_pixels(tipcast::png_frames::read_gray(tipcast::png_frames::encode_gray(frame), "mem"), frame));
  EXPECT_THROW(tipcast::png_frames::encode_gray(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(tipcast::png_frames::encode_gray(cv::Mat(2, 2, CV_32FC1)), std::invalid_argument);
}

TEST(ImageChannel, AdvertiseGivesImageChannelsTheFoxgloveSchemaAndOthersTheirOwn) {
  tipcast::Graph g;
  g.nodes.emplace_back();
  g.nodes.back().name = "rig";
  g.topics.push_back({tipcast::kEventsTopic, MessageType::event, -1, {}});
  g.topics.push_back({"rig/camera", MessageType::image, 0, {}});
  g.topics.push_back({"rig/accel", MessageType::vector3, 0, {}});
  const auto channels = server::protocol::make_channels(g);
  ASSERT_EQ(channels.size(), 3u);
  EXPECT_FALSE(channels[0].image);
  EXPECT_EQ(channels[0].frame_id, "tipcast");
  EXPECT_TRUE(channels[1].image);
  EXPECT_EQ(channels[1].frame_id, "rig");
  EXPECT_FALSE(channels[2].image);

  const json adv = server::protocol::advertise(channels);
  std::map<std::string, json> by_topic;
  for (const json& c : adv["channels"]) by_topic[c["topic"]] = c;
  const json& cam = by_topic.at("/rig/camera");
  EXPECT_EQ(cam["schemaName"], "foxglove.CompressedImage");
  EXPECT_EQ(cam["encoding"], "json");
  EXPECT_EQ(cam["schemaEncoding"], "jsonschema");
  EXPECT_EQ(json::parse(cam["schema"].get<std::string>()), server::compressed_image_schema());
  EXPECT_EQ(by_topic.at("/rig/accel")["schemaName"], "tipcast.vector3");
  EXPECT_EQ(json::parse(by_topic.at("/rig/accel")["schema"].get<std::string>()),
            tipcast::message_json_schema(MessageType::vector3));
  EXPECT_EQ(by_topic.at("/runtime/events")["schemaName"], "tipcast.event");
}

}  // namespace
