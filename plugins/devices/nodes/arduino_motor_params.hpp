// devices.arduino_motor's parameters: the serial link, the requested voltage (settable
// while running), the E.1 firmware's protocol, the reconnect backoff (ReconnectParams),
// the status period.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "tipcast/devices/reconnect.hpp"
#include "tipcast/devices/serial_link.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::devices {

struct ArduinoMotorParams {
  double voltage = 0.0;            ///< V, sign: direction
  double supply = 6.03;            ///< V
  std::string forward = "c";       ///< direction command for positive voltage: c or a
  std::string decoding = "x2";     ///< x2 or x4
  std::int64_t burst_samples = 2000;
  std::int64_t send_ahead = 20;
  bool keep_streaming = true;
  double startup_delay = 2.0;      ///< s
  double idle_timeout = 0.5;       ///< s
  ReconnectParams reconnect;
  double status_period = 5.0;      ///< s
  // The serial port, the device and baud fields (last: GCC 12 at -O3 falsely warns of the
  // nested string as maybe uninitialised when a member after it has an initialiser that may throw).
  SerialLinkOptions link{"/dev/ttyACM0", 9600};

  static void describe(FieldList<ArduinoMotorParams>& f) {
    using S = ArduinoMotorParams;
    f.field(&S::link, &SerialLinkOptions::device, "device",
            "serial device of the Arduino (a /dev/serial/by-id/ link survives replugging)");
    f.field(&S::link, &SerialLinkOptions::baud, "baud", "baud rate (the E.1 firmware: 9600)").range(50, 4000000);
    f.field(&S::voltage, "voltage", "requested motor voltage when no input drives it (sign: direction)")
        .unit("V")
        .range(-60, 60)
        .runtime();
    f.field(&S::supply, "supply", "motor driver (MD10C) supply voltage, section 5.6.2").unit("V").range(0.1, 60);
    f.field(&S::forward, "forward", "direction command for positive voltage: c (clockwise, the firmware's reset state) or a")
        .choices({"c", "a"});
    f.field(&S::decoding, "decoding", "quadrature decoding: x2 (edges of A, Appendix D.10) or x4").choices({"x2", "x4"});
    f.field(&S::burst_samples, "burst_samples", "encoder lines the firmware prints per speed command").range(1, 100000000);
    f.field(&S::send_ahead, "send_ahead", "lines before a burst's end at which the next command is sent").range(0, 100000000);
    f.field(&S::keep_streaming, "keep_streaming", "send '0' bursts while the request is 0, so the encoder is read at rest");
    f.field(&S::startup_delay, "startup_delay", "wait after opening the port before the first command (the Uno resets)")
        .unit("s")
        .range(0, 60);
    f.field(&S::idle_timeout, "idle_timeout", "silence that ends a burst early or repeats an unanswered command")
        .unit("s")
        .range(0.01, 60);
    f.fields_of(&S::reconnect);
    f.field(&S::status_period, "status_period", "period of the counters event while they change (0: never)")
        .unit("s")
        .range(0, 3600);
  }
  std::optional<FieldProblem> validate() const {
    if (auto problem = reconnect.validate()) return problem;
    if (send_ahead >= burst_samples) return FieldProblem{"send_ahead", "must be below burst_samples"};
    return std::nullopt;
  }
};

}  // namespace tipcast::devices
