// fusion.kf: the multisensor Kalman filter of eq. 5.1-5.7 (multisensor_kf.hpp) on the tip's
// kinematics, for comparison with fusion.ekf and for linear experiments.
//
//   input (scalar, m/s^2) --+
//   z1    (scalar, m)     --+--> [fusion.kf] --> estimate (estimate: w, w', var of w)
//   z2    (scalar, m)     --+   optional
//   z3    (scalar, m)     --+   optional
//
// State [w, w'], G = [1 dt; 0 1], B = [dt^2/2; dt], Q = s^2 [dt^4/4 dt^3/2; dt^3/2 dt^2]
// with dt between `input` samples (the control input, e.g. a relative acceleration).
// Measurements z1..z3 (H = [1 0], sd r1..r3) received since the last input sample are
// fused together in information form (eq. 5.3-5.5) before the next prediction.
// An input sample not later than the previous one is dropped, counted and warned about
// once (Context::warn).
#include <optional>
#include <vector>

#include "fusion_node_params.hpp"
#include "tipcast/fusion/multisensor_kf.hpp"
#include "tipcast/sdk/plugin.hpp"

namespace tipcast::fusion {

namespace {

class KfNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    input_in_ = spec.input("input", MessageType::scalar).describe("control input u, m/s^2 (drives the prediction)");
    z_in_[0] = spec.input("z1", MessageType::scalar).describe("measurement of w, m");
    z_in_[1] = spec.input("z2", MessageType::scalar).optional().describe("measurement of w, m");
    z_in_[2] = spec.input("z3", MessageType::scalar).optional().describe("measurement of w, m");
    estimate_out_ = spec.output("estimate", MessageType::estimate, "w (m), w' (m/s), variance of w (m^2)");
    spec.params(params_, "multisensor KF");
  }

  void configure(ConfigureContext&) override {
    kf_.emplace(Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity() * params_.initial_variance);
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    for (int i = 0; i < 3; ++i) {
      if (ctx.is(z_in_[i])) {
        SensorMeasurement s{Eigen::MatrixXd(1, 2), Eigen::MatrixXd(1, 1), Eigen::VectorXd(1)};
        s.h << 1.0, 0.0;
        s.r(0, 0) = params_.r(i) * params_.r(i);
        s.z(0) = m.as<Scalar>().value;
        pending_.push_back(std::move(s));
        return;
      }
    }
    kf_->update_information(pending_);
    pending_.clear();
    if (last_t_) {
      const double dt = time_to_seconds(m.t - *last_t_);
      if (dt <= 0) {
        ctx.count_drop();
        if (!disorder_warned_) {
          disorder_warned_ = true;
          ctx.warn("input samples not later than the previous one are dropped (counted in dropped): the filter cannot go back; "
                   "check the time stamps of the node feeding `input`");
        }
        return;
      }
      Eigen::Matrix2d g;
      g << 1, dt, 0, 1;
      Eigen::MatrixXd b(2, 1);
      b << 0.5 * dt * dt, dt;
      const double s2 = params_.process_noise * params_.process_noise;
      Eigen::Matrix2d q;
      q << 0.25 * dt * dt * dt * dt, 0.5 * dt * dt * dt, 0.5 * dt * dt * dt, dt * dt;
      kf_->predict(g, b, Eigen::VectorXd::Constant(1, m.as<Scalar>().value), s2 * q);
    }
    last_t_ = m.t;
    const auto& x = kf_->state();
    ctx.publish(estimate_out_, m.t, Estimate{x(0), x(1), kf_->covariance()(0, 0)});
  }

 private:
  InputPort input_in_;
  InputPort z_in_[3];
  OutputPort estimate_out_;
  KfNodeParams params_;
  std::optional<MultisensorKf> kf_;
  std::vector<SensorMeasurement> pending_;
  std::optional<Time> last_t_;
  bool disorder_warned_ = false;
};

}  // namespace

KindDescriptor kf_kind() { return kind<KfNode>("fusion.kf", "multisensor Kalman filter of eq. 5.1-5.7 on the tip's kinematics"); }

}  // namespace tipcast::fusion
