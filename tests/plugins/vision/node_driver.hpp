// Drives one node outside a runtime, for tests of what a node does with inputs no real
// source would send (empty frames, wrong image types): a Context that records what the node
// publishes, the events and warnings it raises and the drops it counts.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "configure_context.hpp"
#include "tipcast/sdk/node.hpp"
#include "tipcast/sdk/plugin.hpp"

namespace tipcast_test {

class RecordingContext final : public tipcast::Context {
 public:
  struct Published {
    int port;
    tipcast::Time t, t_avail;
    tipcast::Payload payload;
  };
  tipcast::Time now() const override { return input_ ? input_->t_avail : 0; }
  tipcast::Time end_time() const override { return tipcast::Time{1} << 60; }
  bool has_input() const override { return input_ != nullptr; }
  int input_index() const override { return input_ ? 0 : -1; }
  const tipcast::Message& input() const override { return *input_; }
  void publish(tipcast::OutputPort port, tipcast::Time t, tipcast::Payload payload,
               std::optional<tipcast::Time> t_avail) override {
    published.push_back({port.index, t, t_avail.value_or(now()), std::move(payload)});
  }
  void wake_at(tipcast::Time) override {}
  std::uint64_t seed() const override { return 1; }
  void event(std::string text) override { events.push_back(std::move(text)); }
  /// A warning is an event as well (as in the runtime), and is kept apart in `warnings`.
  void warn(std::string text) override {
    warnings.push_back(text);
    events.push_back(std::move(text));
  }
  const std::string& node_name() const override { return name_; }
  void count_drop(std::uint64_t n) override { drops += n; }

  void set_input(const tipcast::Message* m) { input_ = m; }
  std::vector<Published> published;
  std::vector<std::string> events;
  std::vector<std::string> warnings;
  std::uint64_t drops = 0;

 private:
  const tipcast::Message* input_ = nullptr;
  std::string name_ = "node";
};

/// A node of one kind with its spec, parameters set by name and configured.
class NodeDriver {
 public:
  explicit NodeDriver(const tipcast::KindDescriptor& kind) : node_(kind.create()) {
    node_->setup(spec_);
    for (const auto& p : spec_.params()) values_[p.name] = p.default_value;
  }
  NodeDriver& set(const std::string& name, const tipcast::ParamValue& value) {
    const tipcast::ParamSpec* p = spec_.find_param(name);
    if (!p) throw std::invalid_argument("no parameter " + name);
    p->assign(value);
    values_[name] = value;
    return *this;
  }
  /// As the graph builder does: the parameter structs' validate(), then configure().
  void configure() {
    if (auto problem = spec_.check_groups(values_)) throw tipcast::ConfigError(problem->message, problem->field);
    tipcast::SpecConfigureContext cc(spec_, "node", ".", nullptr, nullptr, &values_);
    node_->configure(cc);
  }
  /// Delivers one message on input 0; returns what the call published.
  std::vector<RecordingContext::Published> deliver(const tipcast::Message& m) {
    const std::size_t before = ctx.published.size();
    ctx.set_input(&m);
    node_->process(ctx);
    ctx.set_input(nullptr);
    return {ctx.published.begin() + static_cast<std::ptrdiff_t>(before), ctx.published.end()};
  }
  void finish() { node_->finish(ctx); }
  int output(const std::string& name) const { return spec_.find_output(name); }
  /// The values published on an output so far.
  std::vector<double> scalars(const std::string& name) const {
    std::vector<double> out;
    for (const auto& p : ctx.published) {
      if (p.port == output(name)) out.push_back(std::get<tipcast::Scalar>(p.payload).value);
    }
    return out;
  }
  RecordingContext ctx;

 private:
  std::unique_ptr<tipcast::Node> node_;
  tipcast::NodeSpec spec_;
  std::map<std::string, tipcast::ParamValue> values_;
};

}  // namespace tipcast_test
