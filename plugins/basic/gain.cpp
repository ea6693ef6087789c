// basic.gain: y = gain * x + offset.
//
//   in (scalar) --> [basic.gain] --> out (scalar)
#include "kinds.hpp"

namespace tipcast::basic {

namespace {

class Gain final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::scalar).describe("x");
    out_ = spec.output("out", MessageType::scalar, "gain * x + offset");
    spec.param(gain_, "gain", 1.0, "multiplies the input").runtime();
    spec.param(offset_, "offset", 0.0, "added after the gain").runtime();
  }
  void process(Context& ctx) override {
    const Message& m = ctx.input();
    ctx.publish(out_, m.t, Scalar{gain_ * m.as<Scalar>().value + offset_}, m.t_avail);
  }

 private:
  InputPort in_;
  OutputPort out_;
  Param<double> gain_, offset_;
};

}  // namespace

KindDescriptor gain_kind() { return kind<Gain>("basic.gain", "scalar gain and offset: y = gain * x + offset"); }

}  // namespace tipcast::basic
