#include "tipcast/sdk/node.hpp"

#include "configure_context.hpp"

namespace tipcast {

InputBuilder NodeSpec::input(std::string name, MessageType type) {
  InputSpec in;
  in.name = std::move(name);
  in.type = type;
  inputs_.push_back(std::move(in));
  return InputBuilder(inputs_.back(), static_cast<int>(inputs_.size()) - 1);
}

OutputPort NodeSpec::output(std::string name, MessageType type, std::string description) {
  outputs_.push_back(OutputSpec{std::move(name), type, {}, std::move(description)});
  return OutputPort{static_cast<int>(outputs_.size()) - 1};
}

ParamSpec& NodeSpec::add_param(std::string name, ParamType type, ParamValue default_value, std::string description) {
  ParamSpec spec;
  spec.name = std::move(name);
  spec.type = type;
  spec.default_value = std::move(default_value);
  spec.description = std::move(description);
  params_.push_back(std::move(spec));
  return params_.back();
}

std::optional<FieldProblem> NodeSpec::check_groups(const std::map<std::string, ParamValue>& values) const {
  for (const ParamGroup& g : groups_) {
    if (auto problem = g.check(values)) return problem;
  }
  return std::nullopt;
}

const ParamSpec* NodeSpec::find_param(std::string_view name) const {
  for (const auto& p : params_) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

int NodeSpec::find_input(std::string_view name) const {
  for (std::size_t i = 0; i < inputs_.size(); ++i) {
    if (inputs_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int NodeSpec::find_output(std::string_view name) const {
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    if (outputs_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

OutputPort SpecConfigureContext::add_output(std::string name, MessageType type, std::string topic) {
  auto& outs = spec_.mutable_outputs();
  outs.push_back(OutputSpec{std::move(name), type, std::move(topic), {}});
  return OutputPort{static_cast<int>(outs.size()) - 1};
}

void SpecConfigureContext::set_param(std::string_view param, const ParamValue& value) {
  const ParamSpec* spec = spec_.find_param(param);
  if (!spec) throw std::logic_error("set_param: no parameter '" + std::string(param) + "'");
  if (auto why = check_param_value(*spec, value)) {
    throw ConfigError(std::string("parameter '").append(param).append("' ").append(*why), std::string(param));
  }
  const ParamValue normalized = normalize_param_value(*spec, value);
  spec->assign(normalized);
  if (values_) (*values_)[std::string(param)] = normalized;
}

}  // namespace tipcast
