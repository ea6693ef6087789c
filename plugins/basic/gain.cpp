// basic.gain: y = gain * x + offset.
//
//   in (scalar) --> [basic.gain] --> out (scalar)
#include "kinds.hpp"

namespace tipcast::basic {

namespace {

struct GainParams {
  double gain = 1.0;
  double offset = 0.0;

  static void describe(FieldList<GainParams>& f) {
    f.field(&GainParams::gain, "gain", "multiplies the input").runtime();
    f.field(&GainParams::offset, "offset", "added after the gain").runtime();
  }
};

class Gain final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::scalar).describe("x");
    out_ = spec.output("out", MessageType::scalar, "gain * x + offset");
    spec.params(params_, "gain");
  }
  void process(Context& ctx) override {
    const Message& m = ctx.input();
    ctx.publish(out_, m.t, Scalar{params_.gain * m.as<Scalar>().value + params_.offset}, m.t_avail);
  }

 private:
  InputPort in_;
  OutputPort out_;
  GainParams params_;
};

}  // namespace

KindDescriptor gain_kind() { return kind<Gain>("basic.gain", "scalar gain and offset: y = gain * x + offset"); }

}  // namespace tipcast::basic
