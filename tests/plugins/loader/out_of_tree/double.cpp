// oot.double: y = factor x (factor 2 by default). The smallest useful tipcast plugin, with one
// parameter: a described struct (docs/plugin-sdk.md). It includes no OpenCV header.
#include <tipcast/sdk/plugin.hpp>

namespace {

struct DoubleParams {
  double factor = 2.0;
  static void describe(tipcast::FieldList<DoubleParams>& f) {
    f.field(&DoubleParams::factor, "factor", "multiplies the input").range(-1e6, 1e6).runtime();
  }
};

class Double final : public tipcast::Node {
 public:
  void setup(tipcast::NodeSpec& spec) override {
    in_ = spec.input("in", tipcast::MessageType::scalar);
    out_ = spec.output("out", tipcast::MessageType::scalar, "factor * in");
    spec.params(params_);
  }
  void process(tipcast::Context& ctx) override {
    const tipcast::Message& m = ctx.input();
    ctx.publish(out_, m.t, tipcast::Scalar{params_.factor * m.as<tipcast::Scalar>().value}, m.t_avail);
  }

 private:
  tipcast::InputPort in_;
  tipcast::OutputPort out_;
  DoubleParams params_;
};

const tipcast::KindDescriptor kKinds[] = {
    tipcast::kind<Double>("oot.double", "doubles a scalar (out-of-tree example)"),
};

}  // namespace

TIPCAST_PLUGIN("oot", "1.0.0", kKinds)
