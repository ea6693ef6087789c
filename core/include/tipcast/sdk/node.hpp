// The node API: what every sensor, filter, model and predictor plugin implements.
//
// A node tells the runtime everything about its interface in setup(), in one place:
//
//   class Gain final : public tipcast::Node {
//    public:
//     void setup(tipcast::NodeSpec& spec) override {
//       in_ = spec.input("in", MessageType::scalar);
//       out_ = spec.output("out", MessageType::scalar);
//       spec.params(params_);  // struct GainParams { double gain = 1.0; describe(...) }
//     }
//     void process(tipcast::Context& ctx) override {
//       const auto& m = ctx.input();
//       ctx.publish(out_, m.t, Scalar{params_.gain * m.as<Scalar>().value});
//     }
//    private:
//     InputPort in_; OutputPort out_; GainParams params_;
//   };
//
// (tipcast/sdk/params.hpp says how a parameter struct describes its fields.)
//
// Life of a node: setup() declares ports and parameters; the runtime validates and
// assigns parameter values; configure() derives state from them (and may add outputs
// whose names depend on parameters, or throw ConfigError); then process() is called
// once per arriving input message, in delivery order, and once per wake-up the node
// scheduled for itself. A source node (spec.source()) gets its first wake-up at t = 0.
// finish() runs once at the end. All state lives in the node object.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "tipcast/sdk/message.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast {

/// What happens to the messages waiting for an input when more than `size` are queued.
enum class QueuePolicy : std::uint8_t {
  block,        ///< keep every message (nothing is lost; the run falls behind instead)
  drop_oldest,  ///< drop the oldest waiting message and count the drop
};

struct InputPort {
  int index = -1;
};
struct OutputPort {
  int index = -1;
};

struct InputSpec {
  std::string name;
  MessageType type = MessageType::any;
  bool optional = false;
  std::size_t queue_size = 1024;
  QueuePolicy policy = QueuePolicy::block;
  std::string description;
};

struct OutputSpec {
  std::string name;
  MessageType type = MessageType::scalar;
  /// Topic the output publishes on; empty means "NODE/OUTPUT". A replay node sets the
  /// recorded topic's name here so downstream nodes refer to it as to the original.
  std::string topic;
  std::string description;
};

class InputBuilder {
 public:
  InputBuilder(InputSpec& spec, int index) : spec_(spec), index_(index) {}
  InputBuilder& optional(bool value = true) {
    spec_.optional = value;
    return *this;
  }
  InputBuilder& queue(std::size_t size, QueuePolicy policy) {
    spec_.queue_size = size;
    spec_.policy = policy;
    return *this;
  }
  InputBuilder& describe(std::string text) {
    spec_.description = std::move(text);
    return *this;
  }
  operator InputPort() const { return InputPort{index_}; }  // NOLINT: builder to handle

 private:
  InputSpec& spec_;
  int index_;
};

/// A described struct a node is configured by: which parameters are its fields, and the
/// struct's validate() run over a copy holding given values (so a change that would make
/// the struct invalid is refused before the node sees it).
struct ParamGroup {
  std::string name;                 ///< the struct's description, for documentation
  std::vector<std::string> fields;  ///< parameter names
  /// Builds a copy of the struct from `values` (parameter name -> value; fields not in it
  /// keep their defaults) and checks it with its validate().
  std::function<std::optional<FieldProblem>(const std::map<std::string, ParamValue>& values)> check;
};

/// A node's declared interface: ports and parameter schema.
class NodeSpec {
 public:
  InputBuilder input(std::string name, MessageType type);
  OutputPort output(std::string name, MessageType type, std::string description = {});

  /// Declares every field of a described struct (FieldList) as a parameter: the node's
  /// `member` starts at the struct's defaults and receives every validated value. `group`
  /// names the struct in documentation ("voltage schedule"); empty: none.
  template <DescribedParams S>
  void params(S& member, std::string group = {});

  /// Marks a source: the node is woken at t = 0 with no input.
  void source(bool value = true) { source_ = value; }
  /// Marks a device node, one that talks to real hardware (ABI 2). The runtime refuses
  /// to run it on the fast clock (check_run(), a configuration error at its `kind:`), and a
  /// run in which it never called Context::device_opened() fails (exit 1) unless
  /// RunOptions::allow_missing_devices, so "ran" and "ran with nothing connected" differ.
  void device(bool value = true) { device_ = value; }

  const std::vector<InputSpec>& inputs() const { return inputs_; }
  const std::vector<OutputSpec>& outputs() const { return outputs_; }
  std::vector<OutputSpec>& mutable_outputs() { return outputs_; }
  std::vector<InputSpec>& mutable_inputs() { return inputs_; }
  const std::vector<ParamSpec>& params() const { return params_; }
  const ParamSpec* find_param(std::string_view name) const;
  const std::vector<ParamGroup>& param_groups() const { return groups_; }
  /// Every group's check over `values`; the first problem found.
  std::optional<FieldProblem> check_groups(const std::map<std::string, ParamValue>& values) const;
  int find_input(std::string_view name) const;
  int find_output(std::string_view name) const;
  bool is_source() const { return source_; }
  bool is_device() const { return device_; }

 private:
  ParamSpec& add_param(std::string name, ParamType type, ParamValue default_value, std::string description);

  std::vector<InputSpec> inputs_;
  std::vector<OutputSpec> outputs_;
  std::vector<ParamSpec> params_;
  std::vector<ParamGroup> groups_;
  bool source_ = false;
  bool device_ = false;
};

/// Raised by configure() (or a factory) for a parameter combination that cannot work.
/// `param` names the offending parameter, so the error points at its line in the file.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& message, std::string param = {})
      : std::runtime_error(message), param_(std::move(param)) {}
  const std::string& param() const { return param_; }

 private:
  std::string param_;
};

/// Given to configure(): adds outputs whose existence depends on parameter values, and
/// lets a node fill parameters the pipeline left unset (from a preset file, say). The
/// runtime implements it; a node sees only this interface.
class ConfigureContext {
 public:
  virtual ~ConfigureContext() = default;
  /// Adds an output; `topic` empty means "NODE/OUTPUT".
  virtual OutputPort add_output(std::string name, MessageType type, std::string topic = {}) = 0;
  /// Sets the type of a declared input (for nodes whose types follow a parameter).
  virtual void set_input_type(InputPort port, MessageType type) = 0;
  virtual const std::string& node_name() const = 0;
  /// Directory of the pipeline file, for resolving relative paths in parameters.
  virtual const std::string& pipeline_dir() const = 0;
  /// Asks that realtime mode run at `speed` simulated seconds per wall second (a replay
  /// played faster or slower than it was recorded).
  virtual void request_realtime_speed(double speed) = 0;
  /// True when the pipeline file (or --set) gave this parameter a value.
  virtual bool is_given(std::string_view param) const = 0;
  /// Sets a parameter as if the pipeline had: checked against the schema (a bad value
  /// throws ConfigError naming the parameter), assigned, and shown in the run's values.
  virtual void set_param(std::string_view param, const ParamValue& value) = 0;
};

/// One named figure of a node's report: a score, a count, a unit.
struct Metric {
  std::string name;
  ParamValue value;
};
using Metrics = std::vector<Metric>;

/// The node's window onto the runtime during process() and finish().
class Context {
 public:
  virtual ~Context() = default;
  /// Current simulated time (the delivery time of the input, or the wake-up time).
  virtual Time now() const = 0;
  /// End of the run (its duration).
  virtual Time end_time() const = 0;
  /// True when this call delivers an input message (false for a wake-up).
  virtual bool has_input() const = 0;
  /// The input port the message arrived on (-1 for a wake-up).
  virtual int input_index() const = 0;
  bool is(InputPort port) const { return has_input() && input_index() == port.index; }
  /// The message being delivered; only valid when has_input().
  virtual const Message& input() const = 0;
  /// Publishes on an output. `t` is when the value is true; the message is delivered
  /// at `t_avail` (default: now), which must not be earlier than now.
  virtual void publish(OutputPort port, Time t, Payload payload, std::optional<Time> t_avail = {}) = 0;
  /// Asks for a wake-up (a process() call without input) at time t >= now.
  virtual void wake_at(Time t) = 0;
  /// A seed for this node, derived from the pipeline seed and the node's name.
  virtual std::uint64_t seed() const = 0;
  /// Publishes a line of text on the runtime's event topic, attributed to this node.
  virtual void event(std::string text) = 0;
  /// The node's name in the pipeline.
  virtual const std::string& node_name() const = 0;
  /// Counts input the node discarded (bad values, out-of-order rows) in its `dropped`.
  virtual void count_drop(std::uint64_t n = 1) = 0;
  /// For a node that runs a thread of its own (a device driver): a function that thread
  /// may call at any time, without blocking, to have the node woken (a process() call
  /// without input) as soon as possible; the node then publishes what its thread handed
  /// over. In realtime mode the wake-up is due at the wall-clock time of the request (never
  /// before now), in fast mode at the current simulated time. Calls after the run ended,
  /// or after the Runtime is gone, do nothing. A run still ends when nothing is scheduled,
  /// so a node waiting for its thread keeps a wake-up of its own pending (wake_at).
  /// Empty when the runtime offers no such thing.
  virtual std::function<void()> waker() { return {}; }
  /// Something the user must hear about (ABI 2; added after waker(), so the vtable
  /// of minor 1 keeps its layout): input the node waits for, drops or cannot use, a
  /// device it cannot open. Publishes `text` on the event topic as event() does (so it is
  /// on runtime/events and in recordings), counts it in the node's `warnings`, and logs
  /// "NODE: text" on the console (RunOptions::log_warning) the first time this node warns
  /// this exact text; later repeats are counted, not logged, and the run reports them once
  /// at its end ("NODE: text (repeated 2 more times, 3 in all)"). So keep the text the same
  /// for the same cause: no times or running counts in it. From finish() the warning is
  /// counted and logged but not published (as event() publishes nothing there).
  /// The default publishes the event only, for contexts that keep no counters.
  virtual void warn(std::string text) { event(std::move(text)); }
  /// A device node (NodeSpec::device) says it has its device open (ABI 2): the first
  /// call counts, later ones (a reconnect) change nothing. Call it from process(), on the
  /// run thread, not from the device's own thread.
  virtual void device_opened() {}
  /// Counts one more occurrence of a warning this node gave with warn(text), without
  /// publishing or logging it: for a node that says a repeated cause once (the device nodes'
  /// repeated faults), so that every occurrence is still counted in its `warnings` and the
  /// end-of-run repeat count is right (ABI 2). A text not warned yet is warned.
  virtual void warn_again(const std::string& text) { (void)text; }
};

class Node {
 public:
  virtual ~Node() = default;
  /// Declares ports and parameters. Called once, before any parameter is assigned.
  virtual void setup(NodeSpec& spec) = 0;
  /// Derives state from the assigned parameters; throws ConfigError if they cannot work.
  virtual void configure(ConfigureContext& /*ctx*/) {}
  /// The one place work happens: an input arrived, or a wake-up came due.
  virtual void process(Context& ctx) = 0;
  /// A runtime-settable parameter was changed (between two process() calls).
  virtual void on_parameter_changed(std::string_view /*name*/) {}
  /// End of the run: flush what is pending.
  virtual void finish(Context& /*ctx*/) {}
  /// What the node reports in the run summary's "metrics" (an evaluation node's scores;
  /// the names and values are its plugin's, docs/recording-format.md); empty for none.
  virtual Metrics metrics() const { return {}; }
};

// ---------------------------------------------------------------------------------
// Template implementation.


template <DescribedParams S>
void NodeSpec::params(S& member, std::string group) {
  ParamGroup g;
  g.name = std::move(group);
  for (const auto& f : fields_of<S>().fields()) {
    ParamSpec& spec = add_param(f.spec.name, f.spec.type, f.spec.default_value, f.spec.description);
    const std::string name = spec.name;
    spec = f.spec;
    spec.group = g.name.empty() ? std::string("params") : g.name;
    f.set(member, f.spec.default_value);
    auto set = f.set;
    spec.assign = [&member, set](const ParamValue& v) { set(member, v); };
    g.fields.push_back(name);
  }
  // The check builds its own copy (never reads `member`): the runtime calls it from the
  // thread that requests a change while the node runs.
  g.check = [](const std::map<std::string, ParamValue>& values) -> std::optional<FieldProblem> {
    if constexpr (requires(const S& s) { { s.validate() } -> std::convertible_to<std::optional<FieldProblem>>; }) {
      S copy{};
      for (const auto& f : fields_of<S>().fields()) {
        auto it = values.find(f.spec.name);
        if (it != values.end()) f.set(copy, normalize_param_value(f.spec, it->second));
      }
      return copy.validate();
    } else {
      (void)values;
      return std::nullopt;
    }
  };
  groups_.push_back(std::move(g));
}

}  // namespace tipcast
