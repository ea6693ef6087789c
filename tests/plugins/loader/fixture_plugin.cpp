// A plugin for the loader tests, shaped by compile definitions: its name, one or two kind
// names, the ABI version it claims, or a null descriptor.
#include <iterator>

#include "tipcast/plugin.hpp"

#ifndef FIXTURE_ABI_MAJOR
#define FIXTURE_ABI_MAJOR TIPCAST_ABI_MAJOR
#endif
#ifndef FIXTURE_ABI_MINOR
#define FIXTURE_ABI_MINOR TIPCAST_ABI_MINOR
#endif

namespace {

struct FixtureParams {
  double factor = 1.0;
  static void describe(tipcast::FieldList<FixtureParams>& f) {
    f.field(&FixtureParams::factor, "factor", "multiplies the input");
  }
};

class FixtureNode final : public tipcast::Node {
 public:
  void setup(tipcast::NodeSpec& spec) override {
    in_ = spec.input("in", tipcast::MessageType::scalar);
    out_ = spec.output("out", tipcast::MessageType::scalar, "factor * in");
    spec.params(params_);
  }
  void process(tipcast::Context& ctx) override {
    const auto& m = ctx.input();
    ctx.publish(out_, m.t, tipcast::Scalar{params_.factor * m.as<tipcast::Scalar>().value}, m.t_avail);
  }

 private:
  tipcast::InputPort in_;
  tipcast::OutputPort out_;
  FixtureParams params_;
};

const tipcast::KindDescriptor kKinds[] = {
    tipcast::kind<FixtureNode>(FIXTURE_KIND_1, "loader test fixture"),
#ifdef FIXTURE_KIND_2
    tipcast::kind<FixtureNode>(FIXTURE_KIND_2, "loader test fixture"),
#endif
};

}  // namespace

extern "C" TIPCAST_EXPORT const tipcast::PluginDescriptor* tipcast_plugin_descriptor() {
#ifdef FIXTURE_NULL_DESCRIPTOR
  return nullptr;
#else
  static const tipcast::PluginDescriptor descriptor{FIXTURE_ABI_MAJOR, FIXTURE_ABI_MINOR, FIXTURE_NAME, "0.0.1",
                                                    kKinds, std::size(kKinds)};
  return &descriptor;
#endif
}
