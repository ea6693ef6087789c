// The device nodes' parameters are described structs (serial_adc_params.hpp,
// arduino_motor_params.hpp, camera_params.hpp; the reconnect backoff and the clock fit
// are the library's ReconnectParams and ClockMapper::Options): each kind's schema is its
// struct's description, field for field; the names, defaults, ranges, units and runtime
// flags are the ones pipelines were written against; and a combination validate() refuses
// is reported at the offending parameter.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arduino_motor_params.hpp"
#include "camera_params.hpp"
#include "devices_harness.hpp"
#include "serial_adc_params.hpp"
#include "tipcast/diagnostics.hpp"
#include "tipcast/plugin_registry.hpp"

namespace {

using namespace tipcast;
using tipcast::devices::ArduinoMotorParams;
using tipcast::devices::CameraParams;
using tipcast::devices::ReconnectParams;
using tipcast::devices::SerialAdcParams;

struct Created {
  std::unique_ptr<Node> node;  // kept alive: the schema's assign functions refer to it
  NodeSpec spec;
};

Created create(const std::string& kind) {
  const auto& registry = devices_test::registry();
  const KindInfo* info = registry.find(kind);
  if (!info) throw std::runtime_error("no kind " + kind);
  Created c;
  c.node = registry.create(*info, c.spec);
  return c;
}

template <class S>
void expect_schema_is_struct(const std::string& kind) {
  SCOPED_TRACE(kind);
  const Created c = create(kind);
  const auto& fields = fields_of<S>().fields();
  const auto& params = c.spec.params();
  ASSERT_EQ(params.size(), fields.size());
  for (std::size_t i = 0; i < params.size(); ++i) {
    const ParamSpec& p = params[i];
    const ParamSpec& f = fields[i].spec;
    SCOPED_TRACE(f.name);
    EXPECT_EQ(p.name, f.name);
    EXPECT_EQ(p.type, f.type);
    EXPECT_EQ(p.default_value, f.default_value);
    EXPECT_EQ(p.default_value, fields[i].get(S{}));
    EXPECT_EQ(p.min, f.min);
    EXPECT_EQ(p.max, f.max);
    EXPECT_EQ(p.unit, f.unit);
    EXPECT_EQ(p.choices, f.choices);
    EXPECT_EQ(p.runtime, f.runtime);
    EXPECT_EQ(p.description, f.description);
    EXPECT_FALSE(p.group.empty());
  }
  // One struct, so one validate(): the node's.
  ASSERT_EQ(c.spec.param_groups().size(), 1u);
  EXPECT_EQ(c.spec.param_groups()[0].fields.size(), fields.size());
}

TEST(DevicesParams, EachKindsSchemaIsItsStructsDescription) {
  expect_schema_is_struct<SerialAdcParams>("devices.serial_adc");
  expect_schema_is_struct<ArduinoMotorParams>("devices.arduino_motor");
  expect_schema_is_struct<CameraParams>("devices.camera");
}

// What pipelines and the docs rely on, written out: the schema as it was declared with
// one spec.param call per parameter before the structs.
struct Row {
  std::string name;
  ParamValue default_value;
  std::optional<double> min = {}, max = {};
  std::string unit = {};
  std::vector<std::string> choices = {};
  bool runtime = false;
};

const std::optional<double> none;

std::vector<Row> reconnect_rows() {
  return {{"reconnect_min", 0.5, 0.01, 600.0, "s"}, {"reconnect_max", 8.0, 0.01, 3600.0, "s"}};
}

void expect_rows(const std::string& kind, const std::vector<Row>& rows) {
  SCOPED_TRACE(kind);
  const Created c = create(kind);
  const auto& params = c.spec.params();
  ASSERT_EQ(params.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    const ParamSpec& p = params[i];
    SCOPED_TRACE(r.name);
    EXPECT_EQ(p.name, r.name);
    EXPECT_EQ(p.default_value, r.default_value) << param_value_text(p.default_value);
    EXPECT_EQ(p.min, r.min);
    EXPECT_EQ(p.max, r.max);
    EXPECT_EQ(p.unit, r.unit);
    EXPECT_EQ(p.choices, r.choices);
    EXPECT_EQ(p.runtime, r.runtime);
    EXPECT_FALSE(p.required);
    EXPECT_FALSE(p.path);
  }
}

std::vector<Row> with_reconnect(std::vector<Row> rows, std::size_t at) {
  const auto r = reconnect_rows();
  rows.insert(rows.begin() + static_cast<std::ptrdiff_t>(at), r.begin(), r.end());
  return rows;
}

TEST(DevicesParams, NamesDefaultsRangesUnitsAndRuntimeFlagsAreThePipelines) {
  using I = std::int64_t;
  expect_rows("devices.serial_adc",
              with_reconnect({{"device", std::string("/dev/ttyACM1"), none, none, ""},
                              {"baud", I{921600}, 50.0, 20000000.0, ""},
                              {"format", std::string("binary"), none, none, "", {"binary", "text"}},
                              {"adc_bits", I{12}, 1.0, 16.0, ""},
                              {"vref", 3.3, 1e-3, 100.0, "V"},
                              {"rate", 11000.0, 1.0, 1e6, "Hz"},
                              {"clock_block", 0.25, 1e-3, 60.0, "s"},
                              {"clock_blocks", I{240}, 2.0, 100000.0, ""},
                              {"status_period", 5.0, 0.0, 3600.0, "s"}},
                             8));
  expect_rows("devices.arduino_motor",
              with_reconnect({{"device", std::string("/dev/ttyACM0"), none, none, ""},
                              {"baud", I{9600}, 50.0, 4000000.0, ""},
                              {"voltage", 0.0, -60.0, 60.0, "V", {}, true},
                              {"supply", 6.03, 0.1, 60.0, "V"},
                              {"forward", std::string("c"), none, none, "", {"c", "a"}},
                              {"decoding", std::string("x2"), none, none, "", {"x2", "x4"}},
                              {"burst_samples", I{2000}, 1.0, 100000000.0, ""},
                              {"send_ahead", I{20}, 0.0, 100000000.0, ""},
                              {"keep_streaming", true, none, none, ""},
                              {"startup_delay", 2.0, 0.0, 60.0, "s"},
                              {"idle_timeout", 0.5, 0.01, 60.0, "s"},
                              {"status_period", 5.0, 0.0, 3600.0, "s"}},
                             11));
  expect_rows("devices.camera",
              with_reconnect({{"device", std::string("0"), none, none, ""},
                              {"api", std::string("auto"), none, none, "", {"auto", "v4l2", "ffmpeg", "gstreamer"}},
                              {"width", I{0}, 0.0, 100000.0, "px"},
                              {"height", I{0}, 0.0, 100000.0, "px"},
                              {"fps", 0.0, 0.0, 10000.0, "Hz"},
                              {"exposure", 0.0, 0.0, 10.0, "s"},
                              {"assumed_exposure", 0.016, 0.0, 10.0, "s"},
                              {"latency", 0.0, 0.0, 10.0, "s"},
                              {"timestamps", std::string("auto"), none, none, "", {"auto", "arrival"}},
                              {"paced", true, none, none, ""},
                              {"loop", false, none, none, ""},
                              {"queue", I{4}, 1.0, 10000.0, ""}},
                             12));
}

TEST(DevicesParams, ReconnectBackoffBelowItsMinimumIsRefused) {
  // The library check, as a SerialLink or camera user would call it.
  ReconnectParams backoff;
  backoff.min_s = 5.0;
  backoff.max_s = 1.0;
  const auto problem = check_fields(backoff);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->field, "reconnect_max");
  EXPECT_EQ(problem->message, "is below reconnect_min");
  backoff.max_s = 5.0;
  EXPECT_FALSE(check_fields(backoff).has_value()) << "equal limits: a constant delay";
  // Each node reports it at the parameter, before any device is touched.
  for (const char* kind : {"devices.serial_adc", "devices.arduino_motor", "devices.camera"}) {
    SCOPED_TRACE(kind);
    const std::string yaml = std::string("name: backoff\nclock: realtime\nduration: 1\nnodes:\n  dev:\n    kind: ") + kind +
                             "\n    params: {reconnect_min: 5, reconnect_max: 1}\n";
    try {
      devices_test::build(yaml);
      ADD_FAILURE() << "a backoff maximum below its minimum was accepted";
    } catch (const ConfigurationFailed& e) {
      const std::string text = e.what();
      EXPECT_NE(text.find("parameter 'dev.reconnect_max' is below reconnect_min"), std::string::npos) << text;
      EXPECT_NE(text.find("devices_test.yaml:7:"), std::string::npos) << "points at the params line\n" << text;
    }
  }
}

TEST(DevicesParams, ArduinoSendAheadMustBeBelowTheBurst) {
  ArduinoMotorParams p;
  p.burst_samples = 20;
  p.send_ahead = 20;
  const auto problem = check_fields(p);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->field, "send_ahead");
  p.send_ahead = 19;
  EXPECT_FALSE(check_fields(p).has_value());
  const std::string yaml =
      "name: burst\nclock: realtime\nduration: 1\nnodes:\n  motor:\n    kind: devices.arduino_motor\n"
      "    params: {burst_samples: 20, send_ahead: 20}\n";
  try {
    devices_test::build(yaml);
    ADD_FAILURE() << "send_ahead equal to burst_samples was accepted";
  } catch (const ConfigurationFailed& e) {
    EXPECT_NE(std::string(e.what()).find("parameter 'motor.send_ahead' must be below burst_samples"), std::string::npos)
        << e.what();
  }
}

}  // namespace
