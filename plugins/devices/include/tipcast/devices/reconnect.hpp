// How a device is reopened after it went missing: a backoff that doubles from `min_s`
// up to `max_s` and returns to the minimum once a connection lasted `min_s` (the serial
// link, serial_link.hpp) or a frame arrived (the camera). One struct, described once, for
// every device node: their `reconnect_min` and `reconnect_max` parameters.
#pragma once

#include <optional>

#include "tipcast/sdk/params.hpp"

namespace tipcast::devices {

struct ReconnectParams {
  double min_s = 0.5;  ///< s, first delay before a reopening attempt
  double max_s = 8.0;  ///< s, longest delay between attempts

  static void describe(FieldList<ReconnectParams>& f) {
    f.field(&ReconnectParams::min_s, "reconnect_min", "first delay before reopening a missing or lost device")
        .unit("s")
        .range(0.01, 600);
    f.field(&ReconnectParams::max_s, "reconnect_max", "longest delay between reopening attempts").unit("s").range(0.01, 3600);
  }
  std::optional<FieldProblem> validate() const {
    if (max_s < min_s) return FieldProblem{"reconnect_max", "is below reconnect_min"};
    return std::nullopt;
  }
};

}  // namespace tipcast::devices
