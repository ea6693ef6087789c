// devices.serial_adc's parameters: the serial link, the frames' form and scale, the clock
// fit (ClockMapper::Options), the reconnect backoff (ReconnectParams), the status period.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "tipcast/devices/clock_mapper.hpp"
#include "tipcast/devices/reconnect.hpp"
#include "tipcast/devices/serial_link.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::devices {

struct SerialAdcParams {
  std::string format = "binary";  ///< "binary" or "text" (AdcStreamParser::Format)
  std::int64_t adc_bits = 12;
  double vref = 3.3;       ///< V
  double rate = 11000.0;   ///< Hz
  ClockMapper::Options clock;
  ReconnectParams reconnect;
  double status_period = 5.0;  ///< s
  // The serial port, the device and baud fields (last: GCC 12 at -O3 falsely warns of the
  // nested string as maybe uninitialised when a member after it has an initialiser that may throw).
  SerialLinkOptions link{"/dev/ttyACM1", 921600};

  static void describe(FieldList<SerialAdcParams>& f) {
    using S = SerialAdcParams;
    f.field(&S::link, &SerialLinkOptions::device, "device", "serial device of the ADC");
    f.field(&S::link, &SerialLinkOptions::baud, "baud", "baud rate (ignored by USB CDC devices)").range(50, 20000000);
    f.field(&S::format, "format", "frame form: binary (16-byte frames) or text (one line per frame)")
        .choices({"binary", "text"});
    f.field(&S::adc_bits, "adc_bits", "ADC resolution; full scale is 2^adc_bits - 1 counts").range(1, 16);
    f.field(&S::vref, "vref", "ADC reference: the voltage of full scale").unit("V").range(1e-3, 100);
    f.field(&S::rate, "rate", "nominal frame rate (sizes the hand-over queue)").unit("Hz").range(1, 1e6);
    f.fields_of(&S::clock);
    f.fields_of(&S::reconnect);
    f.field(&S::status_period, "status_period", "period of the counters event while they change (0: never)")
        .unit("s")
        .range(0, 3600);
  }
  std::optional<FieldProblem> validate() const { return reconnect.validate(); }
};

}  // namespace tipcast::devices
