// The reopen-with-backoff parameters every device node declares, in one place.
#pragma once

#include <string>

#include "tipcast/node.hpp"

namespace tipcast::devices {

struct ReconnectParams {
  Param<double> min, max;

  /// `lost_what` ends the reconnect_min description ("lost port", "failed camera").
  void declare(NodeSpec& spec, const std::string& lost_what) {
    spec.param(min, "reconnect_min", 0.5, std::string("first delay before reopening a missing or ").append(lost_what))
        .unit("s")
        .range(0.01, 600);
    spec.param(max, "reconnect_max", 8.0, "longest delay between reopening attempts").unit("s").range(0.01, 3600);
  }
  void check() const {
    if (max < min) throw ConfigError("reconnect_max is below reconnect_min", "reconnect_max");
  }
};

}  // namespace tipcast::devices
