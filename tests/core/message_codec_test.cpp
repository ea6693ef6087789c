// tipcast/message.hpp and tipcast/message_codec.hpp: payload storage, CSV columns of
// docs/recording-format.md#csv-columns-by-message-type, bit-exact CSV round trips, JSON form and schema.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "tipcast/sdk/message.hpp"
#include "tipcast/sdk/image.hpp"
#include "tipcast/message_codec.hpp"

using namespace tipcast;

namespace {

std::vector<std::string> columns_of(MessageType type) {
  std::vector<std::string> out;
  for (auto c : csv_columns(type)) out.emplace_back(c);
  return out;
}

/// Splits and parses a row as the reader does.
Message reparse(MessageType type, const std::string& row, const ImageReader& reader = {}) {
  const auto owned = split_csv_line(row);
  std::vector<std::string_view> fields(owned.begin(), owned.end());
  return parse_csv_row(type, fields, reader);
}

std::string row_of(const Message& m, const ImageWriter& writer = {}) {
  std::string out;
  append_csv_row(m, out, writer);
  return out;
}

Message msg(Time t, Payload p) {
  Message m;
  m.t = t;
  m.t_avail = t;
  m.payload = std::move(p);
  return m;
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

/// A random finite double drawn from all bit patterns (subnormals, huge, tiny, -0).
double random_finite(std::mt19937_64& rng) {
  while (true) {
    const double d = std::bit_cast<double>(rng());
    if (std::isfinite(d)) return d;
  }
}

}  // namespace

// --- message.hpp -------------------------------------------------------------------

// Fixed-size payloads live inside the variant: no heap, no indirection.
static_assert(std::is_same_v<std::variant_alternative_t<0, Payload>, Scalar>);
static_assert(std::is_same_v<std::variant_alternative_t<1, Payload>, Vector3>);
static_assert(std::is_same_v<std::variant_alternative_t<2, Payload>, Count>);
static_assert(std::is_same_v<std::variant_alternative_t<4, Payload>, Truth>);
static_assert(std::is_same_v<std::variant_alternative_t<5, Payload>, Estimate>);
static_assert(std::is_same_v<std::variant_alternative_t<6, Payload>, Prediction>);
static_assert(std::is_trivially_copyable_v<Scalar> && std::is_trivially_copyable_v<Vector3> &&
              std::is_trivially_copyable_v<Count> && std::is_trivially_copyable_v<Truth> &&
              std::is_trivially_copyable_v<Estimate> && std::is_trivially_copyable_v<Prediction>);
static_assert(sizeof(Payload) >= sizeof(Truth), "the largest fixed payload is held by value");
static_assert(sizeof(Payload) <= sizeof(Truth) + alignof(std::max_align_t), "values in place, nothing more");
static_assert(sizeof(Scalar) == sizeof(double) && sizeof(Vector3) == 3 * sizeof(double));
static_assert(message_type_of<Scalar>() == MessageType::scalar);
static_assert(message_type_of<Vector3>() == MessageType::vector3);
static_assert(message_type_of<Count>() == MessageType::count);
static_assert(message_type_of<Truth>() == MessageType::truth);
static_assert(message_type_of<Estimate>() == MessageType::estimate);
static_assert(message_type_of<Prediction>() == MessageType::prediction);
static_assert(kMessageTypeCount == 8);
static_assert(message_type_of<Image>() == MessageType::image);
static_assert(message_type_of<Event>() == MessageType::event);

TEST(CoreMessage, TypeNamesMatchContract) {
  const std::vector<std::pair<MessageType, std::string>> names = {
      {MessageType::scalar, "scalar"},     {MessageType::vector3, "vector3"},   {MessageType::count, "count"},
      {MessageType::image, "image"},       {MessageType::truth, "truth"},       {MessageType::estimate, "estimate"},
      {MessageType::prediction, "prediction"}, {MessageType::event, "event"},   {MessageType::any, "any"}};
  for (const auto& [type, name] : names) {
    EXPECT_EQ(message_type_name(type), name);
    EXPECT_EQ(message_type_from_name(name), type);
  }
  EXPECT_FALSE(message_type_from_name("Scalar").has_value());
  EXPECT_FALSE(message_type_from_name("").has_value());
  EXPECT_EQ(message_type_of<Image>(), MessageType::image);
  EXPECT_EQ(message_type_of<Event>(), MessageType::event);
}

TEST(CoreMessage, FixedPayloadsAreStoredInsideTheMessage) {
  Message m = msg(5, Vector3{1, 2, 3});
  const auto* inside = reinterpret_cast<const unsigned char*>(&m);
  const auto* value = reinterpret_cast<const unsigned char*>(&m.as<Vector3>());
  EXPECT_GE(value, inside);
  EXPECT_LE(value + sizeof(Vector3), inside + sizeof(Message));
  Message copy = m;
  EXPECT_NE(&copy.as<Vector3>(), &m.as<Vector3>());  // a copy is a copy of the value
  EXPECT_EQ(copy.as<Vector3>().z, 3.0);
  EXPECT_EQ(copy.type(), MessageType::vector3);
}

TEST(CoreMessage, ImagesAreSharedNotCopied) {
  cv::Mat pixels(48, 64, CV_8UC1, cv::Scalar(7));
  Message a = msg(1, make_image(pixels));
  ASSERT_NE(pixels.u, nullptr);
  // A copied message shares the one cv::Mat (Image::frame), not even a new header of it.
  const int pixel_refs = pixels.u->refcount;
  const long before = a.as<Image>().frame.use_count();
  Message b = a;  // what the runtime does when it hands a message on
  Message c = b;
  EXPECT_EQ(b.as<Image>().mat().data, pixels.data);
  EXPECT_EQ(c.as<Image>().mat().data, pixels.data);
  EXPECT_EQ(c.as<Image>().frame, a.as<Image>().frame);
  EXPECT_EQ(a.as<Image>().frame.use_count(), before + 2);
  EXPECT_EQ(pixels.u->refcount, pixel_refs);
  Message moved = std::move(c);
  EXPECT_EQ(moved.as<Image>().mat().data, pixels.data);
  EXPECT_EQ(a.as<Image>().frame.use_count(), before + 2);
  EXPECT_EQ(pixels.u->refcount, pixel_refs);
}

TEST(CoreMessage, EventTextIsShared) {
  Message a = msg(1, make_event("fusion.type = 3"));
  Message b = a;
  EXPECT_EQ(b.as<Event>().text.get(), a.as<Event>().text.get());
  EXPECT_EQ(b.as<Event>().str(), "fusion.type = 3");
  EXPECT_EQ(Event{}.str(), "");  // an empty event reads as empty text, not a crash
}

TEST(CoreMessage, PayloadIsFinite) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(payload_is_finite(Scalar{1.0}));
  EXPECT_TRUE(payload_is_finite(Scalar{std::numeric_limits<double>::max()}));
  EXPECT_TRUE(payload_is_finite(Scalar{std::numeric_limits<double>::denorm_min()}));
  EXPECT_FALSE(payload_is_finite(Scalar{nan}));
  EXPECT_FALSE(payload_is_finite(Scalar{inf}));
  EXPECT_FALSE(payload_is_finite(Scalar{-inf}));
  EXPECT_TRUE(payload_is_finite(Vector3{1, 2, 3}));
  for (int i = 0; i < 3; ++i) {
    Vector3 v{1, 2, 3};
    (i == 0 ? v.x : i == 1 ? v.y : v.z) = nan;
    EXPECT_FALSE(payload_is_finite(v)) << "component " << i;
  }
  EXPECT_TRUE(payload_is_finite(Truth{1, 2, 3, 4, 5, 6}));
  for (int i = 0; i < 6; ++i) {
    Truth t{1, 2, 3, 4, 5, 6};
    double* fields[] = {&t.tip_w, &t.tip_w_dot, &t.tip_w_ddot, &t.base_d, &t.base_v, &t.base_a};
    *fields[i] = (i % 2) ? inf : nan;
    EXPECT_FALSE(payload_is_finite(t)) << "field " << i;
  }
  EXPECT_TRUE(payload_is_finite(Estimate{1, 2, 3}));
  EXPECT_FALSE(payload_is_finite(Estimate{nan, 2, 3}));
  EXPECT_FALSE(payload_is_finite(Estimate{1, inf, 3}));
  EXPECT_FALSE(payload_is_finite(Estimate{1, 2, nan}));
  EXPECT_TRUE(payload_is_finite(Prediction{5, 1, 2}));
  EXPECT_FALSE(payload_is_finite(Prediction{5, nan, 2}));
  EXPECT_FALSE(payload_is_finite(Prediction{5, 1, -inf}));
  EXPECT_TRUE(payload_is_finite(Count{-3}));
  EXPECT_TRUE(payload_is_finite(Image{}));
  EXPECT_TRUE(payload_is_finite(make_event("x")));
}

// --- CSV ---------------------------------------------------------------------------

TEST(CoreCodec, CsvColumnsMatchContractSection5) {
  using V = std::vector<std::string>;
  EXPECT_EQ(columns_of(MessageType::scalar), (V{"t", "value"}));
  EXPECT_EQ(columns_of(MessageType::vector3), (V{"t", "x", "y", "z"}));
  EXPECT_EQ(columns_of(MessageType::count), (V{"t", "count"}));
  EXPECT_EQ(columns_of(MessageType::image), (V{"t", "t_avail", "file"}));
  EXPECT_EQ(columns_of(MessageType::truth), (V{"t", "tip_w", "tip_w_dot", "tip_w_ddot", "base_d", "base_v", "base_a"}));
  EXPECT_EQ(columns_of(MessageType::estimate), (V{"t", "value", "rate", "variance"}));
  EXPECT_EQ(columns_of(MessageType::prediction), (V{"t", "t_target", "value", "variance"}));
  EXPECT_EQ(columns_of(MessageType::event), (V{"t", "text"}));
  EXPECT_THROW(csv_columns(MessageType::any), std::invalid_argument);
}

TEST(CoreCodec, RowsHaveOneFieldPerColumnAndExactTimes) {
  EXPECT_EQ(row_of(msg(1'500'000'000, Scalar{0.25})), "1.500000000,0.25");
  EXPECT_EQ(row_of(msg(1, Vector3{1, -2, 0.5})), "0.000000001,1,-2,0.5");
  EXPECT_EQ(row_of(msg(0, Count{-42})), "0.000000000,-42");
  EXPECT_EQ(row_of(msg(2 * kNanosPerSecond, Truth{1, 2, 3, 4, 5, 6})), "2.000000000,1,2,3,4,5,6");
  EXPECT_EQ(row_of(msg(0, Estimate{0.1, 0.2, 0.3})), "0.000000000,0.1,0.2,0.3");
  EXPECT_EQ(row_of(msg(0, Prediction{150'000'000, 0.001, 1e-9})), "0.000000000,0.150000000,0.001,1e-09");
  for (MessageType type : {MessageType::scalar, MessageType::vector3, MessageType::count, MessageType::truth,
                           MessageType::estimate, MessageType::prediction}) {
    Message m;
    switch (type) {
      case MessageType::scalar: m.payload = Scalar{}; break;
      case MessageType::vector3: m.payload = Vector3{}; break;
      case MessageType::count: m.payload = Count{}; break;
      case MessageType::truth: m.payload = Truth{}; break;
      case MessageType::estimate: m.payload = Estimate{}; break;
      default: m.payload = Prediction{}; break;
    }
    EXPECT_EQ(split_csv_line(row_of(m)).size(), csv_columns(type).size()) << message_type_name(type);
  }
}

TEST(CoreCodec, ImageRowUsesWriterAndKeepsTAvail) {
  cv::Mat pixels(2, 3, CV_8UC1, cv::Scalar(200));
  Message m = msg(1'000'000'000, make_image(pixels));
  m.t_avail = 1'040'000'000;
  const Image* written = nullptr;
  const std::string row = row_of(m, [&](const Image& img) {
    written = &img;
    return std::string("rig.camera/000000.png");
  });
  EXPECT_EQ(row, "1.000000000,1.040000000,rig.camera/000000.png");
  ASSERT_NE(written, nullptr);
  EXPECT_EQ(written->mat().data, pixels.data);
  EXPECT_THROW(row_of(m), std::logic_error);  // no writer: refused, not silently dropped

  std::string asked;
  const Message back = reparse(MessageType::image, row, [&](std::string_view file) {
    asked = std::string(file);
    return make_image(pixels);
  });
  EXPECT_EQ(asked, "rig.camera/000000.png");
  EXPECT_EQ(back.t, m.t);
  EXPECT_EQ(back.t_avail, m.t_avail);
  EXPECT_EQ(back.as<Image>().mat().data, pixels.data);
}

TEST(CoreCodec, RoundTripIsBitExactForDoubles) {
  std::mt19937_64 rng(20240601);
  std::vector<double> specials = {0.0,
                                  -0.0,
                                  0.1,
                                  1.0 / 3.0,
                                  -2.68,
                                  std::numeric_limits<double>::max(),
                                  std::numeric_limits<double>::lowest(),
                                  std::numeric_limits<double>::min(),
                                  std::numeric_limits<double>::denorm_min(),
                                  -std::numeric_limits<double>::denorm_min(),
                                  std::nextafter(1.0, 2.0),
                                  1e-300,
                                  123456789.123456789};
  for (int i = 0; i < 2000; ++i) specials.push_back(random_finite(rng));
  for (std::size_t i = 0; i + 6 <= specials.size(); ++i) {
    const double* v = &specials[i];
    const Time t = static_cast<Time>(rng() % (1000 * kNanosPerSecond));
    {
      const Message back = reparse(MessageType::scalar, row_of(msg(t, Scalar{v[0]})));
      ASSERT_EQ(back.t, t);
      ASSERT_TRUE(same_bits(back.as<Scalar>().value, v[0])) << row_of(msg(t, Scalar{v[0]}));
    }
    {
      const Message back = reparse(MessageType::vector3, row_of(msg(t, Vector3{v[0], v[1], v[2]})));
      const auto& p = back.as<Vector3>();
      ASSERT_TRUE(same_bits(p.x, v[0]) && same_bits(p.y, v[1]) && same_bits(p.z, v[2]));
    }
    {
      const Message back = reparse(MessageType::truth, row_of(msg(t, Truth{v[0], v[1], v[2], v[3], v[4], v[5]})));
      const auto& p = back.as<Truth>();
      ASSERT_TRUE(same_bits(p.tip_w, v[0]) && same_bits(p.tip_w_dot, v[1]) && same_bits(p.tip_w_ddot, v[2]) &&
                  same_bits(p.base_d, v[3]) && same_bits(p.base_v, v[4]) && same_bits(p.base_a, v[5]));
    }
    {
      const Message back = reparse(MessageType::estimate, row_of(msg(t, Estimate{v[0], v[1], v[2]})));
      const auto& p = back.as<Estimate>();
      ASSERT_TRUE(same_bits(p.value, v[0]) && same_bits(p.rate, v[1]) && same_bits(p.variance, v[2]));
    }
    {
      const Time target = t + static_cast<Time>(rng() % kNanosPerSecond);
      const Message back = reparse(MessageType::prediction, row_of(msg(t, Prediction{target, v[3], v[4]})));
      const auto& p = back.as<Prediction>();
      ASSERT_EQ(p.t_target, target);
      ASSERT_TRUE(same_bits(p.value, v[3]) && same_bits(p.variance, v[4]));
    }
  }
  for (std::int64_t c : {std::int64_t{0}, std::int64_t{-1}, std::numeric_limits<std::int64_t>::max(),
                         std::numeric_limits<std::int64_t>::min()}) {
    EXPECT_EQ(reparse(MessageType::count, row_of(msg(3, Count{c}))).as<Count>().count, c);
  }
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(-0.0), "-0");
}

TEST(CoreCodec, RowRoundTripKeepsTimeAsTAvailForNonImages) {
  const Message back = reparse(MessageType::scalar, "3.000000007,1");
  EXPECT_EQ(back.t, 3'000'000'007);
  EXPECT_EQ(back.t_avail, back.t);
}

TEST(CoreCodec, EventTextWithCommasQuotesAndNewlinesRoundTrips) {
  const Message m = msg(1, make_event("param a.b = [1, 2] \"quoted\"\nsecond line"));
  const std::string row = row_of(m);
  EXPECT_EQ(row.find('\n'), std::string::npos);  // a row is one line
  const Message back = reparse(MessageType::event, row);
  EXPECT_EQ(back.as<Event>().str(), "param a.b = [1, 2] \"quoted\" second line");
  EXPECT_EQ(back.t, 1);
}

TEST(CoreCodec, SplitCsvLine) {
  using V = std::vector<std::string>;
  EXPECT_EQ(split_csv_line("a,b,,c"), (V{"a", "b", "", "c"}));
  EXPECT_EQ(split_csv_line(""), (V{""}));
  EXPECT_EQ(split_csv_line("1,\"x,y\"\r"), (V{"1", "x,y"}));
  EXPECT_EQ(split_csv_line("\"a\"\"b\""), (V{"a\"b"}));
  EXPECT_THROW(split_csv_line("1,\"open"), std::invalid_argument);
}

TEST(CoreCodec, MalformedRowsAreRejectedNamingTheColumn) {
  struct Case {
    MessageType type;
    std::string row;
    std::string column;  // expected in the message ("" for a column count problem)
  };
  const std::vector<Case> cases = {
      {MessageType::scalar, "1.0", ""},
      {MessageType::scalar, "abc,1", "'t'"},
      {MessageType::scalar, "1e3,1", "'t'"},
      {MessageType::scalar, "1.0,", "'value'"},
      {MessageType::scalar, "1.0,1.5x", "'value'"},
      {MessageType::scalar, "1.0, 1.5", "'value'"},
      {MessageType::scalar, "1.0,--1", "'value'"},
      {MessageType::vector3, "1.0,1,2", ""},
      {MessageType::vector3, "1.0,1,y,3", "'y'"},
      {MessageType::count, "1.0,1.5", "'count'"},
      {MessageType::count, "1.0,99999999999999999999", "'count'"},
      {MessageType::truth, "1.0,1,2,3,4,5,six", "'base_a'"},
      {MessageType::estimate, "1.0,1,2,var", "'variance'"},
      {MessageType::prediction, "1.0,later,1,2", "'t_target'"},
      {MessageType::prediction, "1.0,2.0,1", ""},
      {MessageType::image, "1.0,0.5,f.png", "'t_avail'"},  // t_avail before t
      {MessageType::image, "1.0,x,f.png", "'t_avail'"},
  };
  for (const auto& c : cases) {
    try {
      reparse(c.type, c.row, [](std::string_view) { return make_image(cv::Mat(1, 1, CV_8UC1)); });
      ADD_FAILURE() << "accepted " << message_type_name(c.type) << " row '" << c.row << "'";
    } catch (const std::invalid_argument& e) {
      if (c.column.empty()) {
        EXPECT_NE(std::string(e.what()).find("columns"), std::string::npos) << e.what();
      } else {
        EXPECT_NE(std::string(e.what()).find(c.column), std::string::npos) << c.row << ": " << e.what();
      }
    }
  }
  EXPECT_THROW(reparse(MessageType::image, "1.0,1.0,f.png"), std::invalid_argument);  // no image reader
  EXPECT_THROW(reparse(MessageType::any, "1.0,1"), std::invalid_argument);
}

TEST(CoreCodec, ExtraTrailingColumnsAreAllowed) {
  // Later versions may add columns at the end of a CSV (docs/recording-format.md#csv-columns-by-message-type).
  const Message back = reparse(MessageType::scalar, "1.000000000,2.5,extra,more");
  EXPECT_EQ(back.as<Scalar>().value, 2.5);
}

// --- JSON --------------------------------------------------------------------------

TEST(CoreCodec, JsonForm) {
  Message m = msg(1'500'000'000, Prediction{1'650'000'000, 0.002, 1e-6});
  m.seq = 17;
  m.t_avail = 1'600'000'000;
  const auto j = message_to_json(m);
  EXPECT_DOUBLE_EQ(j.at("t").get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j.at("t_avail").get<double>(), 1.6);
  EXPECT_EQ(j.at("seq").get<std::uint64_t>(), 17u);
  EXPECT_DOUBLE_EQ(j.at("t_target").get<double>(), 1.65);
  EXPECT_DOUBLE_EQ(j.at("value").get<double>(), 0.002);
  EXPECT_DOUBLE_EQ(j.at("variance").get<double>(), 1e-6);

  const auto img = message_to_json(msg(0, make_image(cv::Mat(48, 64, CV_8UC1))));
  EXPECT_EQ(img.at("width"), 64);
  EXPECT_EQ(img.at("height"), 48);
  EXPECT_FALSE(img.contains("data"));  // described by size, not pixels

  const auto cnt = message_to_json(msg(0, Count{-5}));
  EXPECT_TRUE(cnt.at("count").is_number_integer());
  EXPECT_EQ(cnt.at("count"), -5);
  EXPECT_EQ(message_to_json(msg(0, make_event("hello"))).at("text"), "hello");
  const auto v = message_to_json(msg(0, Vector3{1, 2, 3}));
  EXPECT_EQ(v.at("x"), 1.0);
  EXPECT_EQ(v.at("y"), 2.0);
  EXPECT_EQ(v.at("z"), 3.0);
}

// assign_message_json refills an object a previous message of the type left: the same
// document as message_to_json, field for field and byte for byte once dumped.
TEST(CoreCodec, AssignMessageJsonReusesAnObjectAndGivesTheSameDocument) {
  const std::vector<std::pair<Message, Message>> pairs = {
      {msg(1, Scalar{1.5}), msg(2, Scalar{-2.25})},
      {msg(1, Vector3{1, 2, 3}), msg(3, Vector3{4, 5, 6e-9})},
      {msg(1, Truth{1, 2, 3, 4, 5, 6}), msg(9, Truth{-1, 0, 1e300, 4, 5, 0.1})},
      {msg(1, Estimate{1, 2, 3}), msg(2, Estimate{0.001, -2, 7})},
      {msg(1, Prediction{5, 2, 3}), msg(2, Prediction{7'000'000'001, 0.5, 1})},
      {msg(1, Count{2}), msg(2, Count{-9})},
      {msg(1, make_event("first")), msg(2, make_event("second, longer"))}};
  for (auto [first, second] : pairs) {
    second.seq = 41;
    nlohmann::json reused = nlohmann::json::object();
    assign_message_json(first, reused);
    EXPECT_EQ(reused, message_to_json(first));
    assign_message_json(second, reused);
    EXPECT_EQ(reused, message_to_json(second));
    EXPECT_EQ(reused.dump(), message_to_json(second).dump());
  }
}

TEST(CoreCodec, JsonSchemaDescribesTheJsonForm) {
  const std::vector<Message> samples = {
      msg(0, Scalar{1}),          msg(0, Vector3{1, 2, 3}),         msg(0, Count{2}),
      msg(0, make_image(cv::Mat(2, 2, CV_8UC1))), msg(0, Truth{1, 2, 3, 4, 5, 6}), msg(0, Estimate{1, 2, 3}),
      msg(0, Prediction{1, 2, 3}), msg(0, make_event("e"))};
  for (const Message& m : samples) {
    const auto schema = message_json_schema(m.type());
    const auto json = message_to_json(m);
    SCOPED_TRACE(std::string(message_type_name(m.type())));
    EXPECT_EQ(schema.at("$schema"), "https://json-schema.org/draft/2020-12/schema");
    EXPECT_EQ(schema.at("type"), "object");
    EXPECT_EQ(schema.at("title"), std::string(message_type_name(m.type())));
    const auto& props = schema.at("properties");
    std::set<std::string> schema_keys, json_keys, required;
    for (auto& [k, v] : props.items()) schema_keys.insert(k);
    for (auto& [k, v] : json.items()) json_keys.insert(k);
    for (const auto& r : schema.at("required")) required.insert(r.get<std::string>());
    EXPECT_EQ(schema_keys, json_keys);
    EXPECT_EQ(required, json_keys);
    for (auto& [k, v] : json.items()) {
      const std::string type = props.at(k).at("type");
      if (type == "integer") {
        EXPECT_TRUE(v.is_number_integer()) << k;
      } else if (type == "number") {
        EXPECT_TRUE(v.is_number()) << k;
      } else {
        EXPECT_EQ(type, "string") << k;
        EXPECT_TRUE(v.is_string()) << k;
      }
    }
  }
  EXPECT_THROW(message_json_schema(MessageType::any), std::invalid_argument);
}
