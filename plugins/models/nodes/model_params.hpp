// Declares a model node's physical constants from the shared table (model_constants.hpp)
// and resolves them at configure time: built-in thesis values, then the named preset for
// every constant the pipeline did not set, then the pipeline's own values.
#pragma once

#include <deque>
#include <string>

#include "tipcast/models/model_constants.hpp"
#include "tipcast/node.hpp"

namespace tipcast::models {

class ModelParams {
 public:
  /// Declares `preset` and the constants of `groups`, defaulting to the thesis values.
  void declare(NodeSpec& spec, unsigned groups);
  /// The constants as assigned, after the preset filled what the pipeline left unset.
  /// Throws ConfigError naming `preset` for a missing or bad preset file.
  MflmParams resolve(ConfigureContext& ctx);

 private:
  struct Entry {
    const ModelConstant* constant;
    Param<double> value;
  };
  std::deque<Entry> entries_;  // deque: Param addresses stay valid as entries are added
  Param<std::string> preset_;
};

/// Holds the last input value and its time, so a model advances with a zero-order hold:
/// each new sample first advances the model over the gap at the previous value.
struct HeldInput {
  bool started = false;
  Time t = 0;
  double value = 0.0;
  bool warned = false;  ///< a sample out of order was warned about
};

}  // namespace tipcast::models
