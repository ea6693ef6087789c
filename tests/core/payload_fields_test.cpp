// tipcast/payload_fields.hpp: the one description of the payloads' numeric fields, which the
// codec (CSV columns, rows, JSON, schema), payload_is_finite and the server's history iterate.
#include "tipcast/payload_fields.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "tipcast/message_codec.hpp"

using namespace tipcast;

namespace {

std::vector<std::string> names_of(MessageType type) {
  std::vector<std::string> out;
  for (const PayloadField& f : payload_fields(type)) out.emplace_back(f.name);
  return out;
}

TEST(CorePayloadFields, EveryNumericTypeIsDescribedInColumnOrder) {
  using V = std::vector<std::string>;
  EXPECT_EQ(names_of(MessageType::scalar), (V{"value"}));
  EXPECT_EQ(names_of(MessageType::vector3), (V{"x", "y", "z"}));
  EXPECT_EQ(names_of(MessageType::count), (V{"count"}));
  EXPECT_EQ(names_of(MessageType::truth), (V{"tip_w", "tip_w_dot", "tip_w_ddot", "base_d", "base_v", "base_a"}));
  EXPECT_EQ(names_of(MessageType::estimate), (V{"value", "rate", "variance"}));
  EXPECT_EQ(names_of(MessageType::prediction), (V{"t_target", "value", "variance"}));
  for (MessageType t : {MessageType::image, MessageType::event, MessageType::any}) {
    EXPECT_TRUE(payload_fields(t).empty());
    EXPECT_FALSE(has_payload_fields(t));
  }
  EXPECT_EQ(payload_fields(MessageType::count)[0].kind, FieldKind::integer);
  EXPECT_EQ(payload_fields(MessageType::prediction)[0].kind, FieldKind::time);
  for (std::size_t i = 0; i < kMessageTypeCount; ++i) {
    const auto type = static_cast<MessageType>(i);
    EXPECT_LE(payload_fields(type).size(), kMaxPayloadFields);
    if (!has_payload_fields(type)) continue;
    // The CSV columns are `t` and the table's names.
    const auto cols = csv_columns(type);
    ASSERT_EQ(cols.size(), payload_fields(type).size() + 1) << message_type_name(type);
    EXPECT_EQ(cols[0], "t");
    for (std::size_t k = 0; k < payload_fields(type).size(); ++k) EXPECT_EQ(cols[k + 1], payload_fields(type)[k].name);
  }
}

TEST(CorePayloadFields, ReadersAndWritersReachTheNamedMember) {
  Payload truth = Truth{1, 2, 3, 4, 5, 6};
  const auto fields = payload_fields(MessageType::truth);
  for (std::size_t k = 0; k < fields.size(); ++k) {
    EXPECT_EQ(fields[k].read_real(truth), static_cast<double>(k + 1)) << fields[k].name;
    fields[k].write_real(truth, -static_cast<double>(k));
  }
  const Truth& t = std::get<Truth>(truth);
  EXPECT_EQ(t.tip_w, 0.0);
  EXPECT_EQ(t.tip_w_dot, -1.0);
  EXPECT_EQ(t.base_a, -5.0);

  Payload p = Prediction{1'500'000'000, 0.25, 0.5};
  const auto pf = payload_fields(MessageType::prediction);
  EXPECT_EQ(pf[0].read_integer(p), 1'500'000'000);
  EXPECT_EQ(pf[0].read_double(p), 1.5);  // a time in seconds
  EXPECT_EQ(pf[1].read_real(p), 0.25);
  pf[0].write_integer(p, 7);
  pf[2].write_real(p, 9.0);
  EXPECT_EQ(std::get<Prediction>(p).t_target, 7);
  EXPECT_EQ(std::get<Prediction>(p).variance, 9.0);

  Payload c = Count{std::numeric_limits<std::int64_t>::min()};
  EXPECT_EQ(payload_fields(MessageType::count)[0].read_integer(c), std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(payload_fields(MessageType::count)[0].read_double(c), -9.223372036854775808e18);
}

TEST(CorePayloadFields, DefaultPayloadHasTheTypeAndZeroFields) {
  for (std::size_t i = 0; i < kMessageTypeCount; ++i) {
    const auto type = static_cast<MessageType>(i);
    const Payload p = default_payload(type);
    EXPECT_EQ(p.index(), i) << message_type_name(type);
    for (const PayloadField& f : payload_fields(type)) EXPECT_EQ(f.read_double(p), 0.0) << f.name;
  }
  EXPECT_THROW(default_payload(MessageType::any), std::invalid_argument);
}

}  // namespace
