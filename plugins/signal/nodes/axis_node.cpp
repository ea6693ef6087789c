// signal.axis: one component of a vector3 stream as a scalar stream (to score, integrate or
// plot one accelerometer axis).
//
//   in (vector3) --> [signal.axis] --> out (scalar: the chosen component, same t)
//
// Parameters: axis (x | y | z, default x), scale (multiplies the component, default 1),
// offset (added after scaling, default 0). Samples that are not finite or not later than
// the previous one are dropped and counted.
#include "kinds.hpp"

namespace tipcast::signal {

namespace {

struct AxisParams {
  std::string axis = "x";
  double scale = 1.0;
  double offset = 0.0;

  static void describe(FieldList<AxisParams>& f) {
    f.field(&AxisParams::axis, "axis", "component taken").choices({"x", "y", "z"});
    f.field(&AxisParams::scale, "scale", "multiplies the component").runtime();
    f.field(&AxisParams::offset, "offset", "added after scaling").runtime();
  }
};

class AxisNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::vector3).describe("vector3 stream");
    out_ = spec.output("out", MessageType::scalar, "scale * component + offset");
    spec.params(params_, "axis");
  }
  void configure(ConfigureContext&) override { index_ = params_.axis[0] - 'x'; }
  void process(Context& ctx) override {
    const Message& m = ctx.input();
    const auto& v = m.as<Vector3>();
    const double c = index_ == 0 ? v.x : index_ == 1 ? v.y : v.z;
    if (!gate_.accept(ctx, m.t, c)) return;
    ctx.publish(out_, m.t, Scalar{params_.scale * c + params_.offset});
  }

 private:
  InputPort in_;
  OutputPort out_;
  AxisParams params_;
  int index_ = 0;
  SampleGate gate_;
};

}  // namespace

KindDescriptor axis_kind() { return kind<AxisNode>("signal.axis", "one component of a vector3 stream as a scalar"); }

}  // namespace tipcast::signal
