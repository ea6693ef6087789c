// oot.double: y = 2 x. The smallest useful tipcast plugin.
#include <tipcast/plugin.hpp>

namespace {

class Double final : public tipcast::Node {
 public:
  void setup(tipcast::NodeSpec& spec) override {
    in_ = spec.input("in", tipcast::MessageType::scalar);
    out_ = spec.output("out", tipcast::MessageType::scalar, "2 * in");
  }
  void process(tipcast::Context& ctx) override {
    const tipcast::Message& m = ctx.input();
    ctx.publish(out_, m.t, tipcast::Scalar{2.0 * m.as<tipcast::Scalar>().value}, m.t_avail);
  }

 private:
  tipcast::InputPort in_;
  tipcast::OutputPort out_;
};

const tipcast::KindDescriptor kKinds[] = {
    tipcast::kind<Double>("oot.double", "doubles a scalar (out-of-tree example)"),
};

}  // namespace

TIPCAST_PLUGIN("oot", "1.0.0", kKinds)
