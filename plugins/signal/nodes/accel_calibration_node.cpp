// signal.accel_calibration: raw accelerometer voltages to accelerations (thesis eq. 3.1,
// Table 4.2 defaults; tipcast/signal/accel_calibration.hpp).
//
//   raw (vector3, V) --> [signal.accel_calibration] --> accel (vector3, m/s^2)
//
//   a_i = (V_i - offset_i) / gain_i * gravity      i = x, y, z
//
// Parameters: offset_x/y/z (V at 0 g; 0.96885, 1.0187, 1.2715), gain_x/y/z (V per g;
// 0.43215, 0.4383, 0.4305), gravity (9.81 m/s^2). All may change while running (a new
// calibration from `tipcast identify accel`). An axis facing towards gravity reads +g: the
// rig's z axis reads about +9.81 at rest. Samples with a non-finite voltage or a time not
// after the previous one are dropped and counted.
#include "kinds.hpp"
#include "tipcast/signal/accel_calibration.hpp"

namespace tipcast::signal {

namespace {

class AccelCalibrationNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    raw_in_ = spec.input("raw", MessageType::vector3).describe("raw output voltages x, y, z, V (rig/accel)");
    accel_out_ = spec.output("accel", MessageType::vector3, "acceleration x, y, z, m/s^2 (eq. 3.1); z reads +g at rest");
    spec.params(calibration_, "accelerometer calibration");
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    const auto& v = m.as<Vector3>();
    const std::array<double, 3> volts = {v.x, v.y, v.z};
    if (!gate_.accept(ctx, m.t, volts, 3)) return;
    std::array<double, 3> a{};
    for (int i = 0; i < 3; ++i) a[i] = calibration_.to_accel(i, volts[i]);
    ctx.publish(accel_out_, m.t, Vector3{a[0], a[1], a[2]}, m.t_avail);
  }

 private:
  InputPort raw_in_;
  OutputPort accel_out_;
  AccelCalibration calibration_;
  SampleGate gate_{"raw"};
};

}  // namespace

KindDescriptor accel_calibration_kind() {
  return kind<AccelCalibrationNode>("signal.accel_calibration", "accelerometer volts to m/s^2 (eq. 3.1, Table 4.2)");
}

}  // namespace tipcast::signal
