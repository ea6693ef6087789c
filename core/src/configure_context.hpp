// The runtime's ConfigureContext: what configure() may touch of the graph being built.
// Internal to the host (the graph builder and test harnesses); a node sees only the
// interface in tipcast/sdk/node.hpp.
#pragma once

#include <map>
#include <set>
#include <string>

#include "tipcast/sdk/node.hpp"

namespace tipcast {

class SpecConfigureContext final : public ConfigureContext {
 public:
  /// `realtime_speed`, `given` and `values` are optional (a harness configuring one node).
  SpecConfigureContext(NodeSpec& spec, std::string node_name, std::string pipeline_dir, double* realtime_speed = nullptr,
                       const std::set<std::string>* given = nullptr,
                       std::map<std::string, ParamValue>* values = nullptr)
      : spec_(spec),
        node_name_(std::move(node_name)),
        pipeline_dir_(std::move(pipeline_dir)),
        realtime_speed_(realtime_speed),
        given_(given),
        values_(values) {}

  OutputPort add_output(std::string name, MessageType type, std::string topic = {}) override;
  void set_input_type(InputPort port, MessageType type) override { spec_.mutable_inputs().at(port.index).type = type; }
  const std::string& node_name() const override { return node_name_; }
  const std::string& pipeline_dir() const override { return pipeline_dir_; }
  void request_realtime_speed(double speed) override {
    if (realtime_speed_) *realtime_speed_ = speed;
  }
  bool is_given(std::string_view param) const override {
    return given_ && given_->count(std::string(param)) > 0;
  }
  void set_param(std::string_view param, const ParamValue& value) override;

 private:
  NodeSpec& spec_;
  std::string node_name_;
  std::string pipeline_dir_;
  double* realtime_speed_;
  const std::set<std::string>* given_;
  std::map<std::string, ParamValue>* values_;
};

}  // namespace tipcast
