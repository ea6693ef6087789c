// signal.displacement: the tip's deflection relative to the base from the tip accelerometer
// and the platform velocity, as Appendix D.7 computes it: the acceleration integrated to the
// tip's velocity, the platform velocity subtracted, integrated again (trapezoidal, eq. 3.5),
// and the mean over a trailing window removed. This is the drifting accelerometer-only
// estimate the thesis plots in section 6.3 (the fusion corrects it with the camera).
//
//   accel    (vector3, m/s^2) --+
//                               +--> [signal.displacement] --> displacement (scalar, m)
//   velocity (scalar, m/s)    --+                           --> rate (scalar, m/s)
//   (optional: odometry.encoder/velocity)
//
// Sign: the rig's convention (docs/conventions.md#signs, truth tip_w): w is the tip's lag behind the
// base, positive backwards. The accelerometer's x reads the tip's absolute acceleration
// base_a - w'', so with u = integral of a_x (the tip's absolute velocity) and v_p the
// platform velocity (the tip starting at rest relative to the base):
//   rate          w' = v_p - u                      (D.7: vel = cumtrapz(a) - v, negated)
//   displacement  w  = W - mean(W over the last mean_window s),  W = integral of w'
// D.7 re-integrates a batch of its last 1000 samples from zero at every call and removes that
// batch's mean; here both integrals run continuously (optionally leaky, `leak`) and the mean
// is a running one over `mean_window` seconds (0: none). The platform velocity is held from
// its latest message (zero before the first, or when `velocity` is not connected: then the
// platform's own motion is in the estimate).
//
// Parameters: axis (x | y | z, default x: along the vibration), mean_window (s, default 2),
// leak (s, time constant of both integrators' leak, 0 = none, as D.7), publish_every (publish
// one sample in N, default 1: every accelerometer sample), subtract (m/s^2 taken off the axis
// before integrating, default 0; e.g. 9.81 to integrate the z axis's error from 1 g). Samples that are not finite or not
// later than the previous one are dropped and counted.
#include <deque>

#include "kinds.hpp"
#include "tipcast/signal/integrator.hpp"

namespace tipcast::signal {

namespace {

struct DisplacementParams {
  std::string axis = "x";
  double mean_window = 2.0;   ///< s
  double leak = 0.0;          ///< s
  std::int64_t publish_every = 1;
  double subtract = 0.0;      ///< m/s^2

  static void describe(FieldList<DisplacementParams>& f) {
    f.field(&DisplacementParams::axis, "axis", "accelerometer axis along the vibration").choices({"x", "y", "z"});
    f.field(&DisplacementParams::mean_window, "mean_window", "trailing window whose mean is removed (0: none)").unit("s").min(0);
    f.field(&DisplacementParams::leak, "leak", "leak time constant of both integrations (0: none)").unit("s").min(0);
    f.field(&DisplacementParams::publish_every, "publish_every", "publish one sample in N").range(1, 1e6);
    f.field(&DisplacementParams::subtract, "subtract", "known constant acceleration taken off the axis first (e.g. 9.81 on z)")
        .unit("m/s^2");
  }
};

class DisplacementNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    accel_in_ = spec.input("accel", MessageType::vector3).describe("calibrated tip acceleration, m/s^2 (x used)");
    velocity_in_ = spec.input("velocity", MessageType::scalar).optional().describe("platform velocity, m/s");
    displacement_out_ = spec.output("displacement", MessageType::scalar,
                                    "tip deflection w relative to the base (lag positive), m; drifts");
    rate_out_ = spec.output("rate", MessageType::scalar, "deflection rate w', m/s");
    spec.params(params_, "displacement");
  }

  void configure(ConfigureContext&) override {
    axis_index_ = params_.axis[0] - 'x';
    position_ = Integrator(IntegrationRule::trapezoidal, params_.leak);
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    if (ctx.is(velocity_in_)) {
      const double v = m.as<Scalar>().value;
      if (std::isfinite(v)) {
        platform_v_ = v;
      } else {
        ctx.count_drop();
      }
      return;
    }
    const auto& a = m.as<Vector3>();
    const double ax = (axis_index_ == 0 ? a.x : axis_index_ == 1 ? a.y : a.z) - params_.subtract;
    if (!gate_.accept(ctx, m.t, ax)) return;
    const double t = time_to_seconds(m.t);
    // The relative velocity w' integrates v_p' - a_x (trapezoidal for a_x; v_p enters by its
    // change since the last sample, so without a leak rate = v_p - integral of a_x exactly).
    if (started_) {
      const double h = t - last_t_;
      const double decay = params_.leak > 0 ? std::exp(-h / params_.leak) : 1.0;
      rate_ = decay * rate_ + (platform_v_ - last_platform_v_) - 0.5 * h * (last_ax_ + ax);
    } else {
      rate_ = 0.0;  // the tip starts at rest relative to the base
      started_ = true;
    }
    last_t_ = t, last_ax_ = ax, last_platform_v_ = platform_v_;
    const double rate = rate_;
    buffer_.clear();
    position_.push(t, rate, buffer_);
    const double w = buffer_.back().y;
    double out = w;
    if (params_.mean_window > 0) {
      window_.emplace_back(m.t, w);
      sum_ += w;
      const Time span = seconds_to_time(params_.mean_window);
      while (window_.front().first < m.t - span) {
        sum_ -= window_.front().second;
        window_.pop_front();
      }
      if (++since_resum_ >= window_.size() + 1024) {
        since_resum_ = 0;
        sum_ = 0;
        for (const auto& s : window_) sum_ += s.second;
      }
      out = w - sum_ / static_cast<double>(window_.size());
    }
    if (count_++ % static_cast<std::uint64_t>(params_.publish_every) != 0) return;
    ctx.publish(displacement_out_, m.t, Scalar{out});
    ctx.publish(rate_out_, m.t, Scalar{rate});
  }

 private:
  InputPort accel_in_, velocity_in_;
  OutputPort displacement_out_, rate_out_;
  DisplacementParams params_;
  int axis_index_ = 0;
  Integrator position_;
  bool started_ = false;
  double rate_ = 0, last_t_ = 0, last_ax_ = 0, last_platform_v_ = 0;
  std::vector<Integrator::Output> buffer_;
  SampleGate gate_{"accel"};
  double platform_v_ = 0.0;
  std::deque<std::pair<Time, double>> window_;
  double sum_ = 0.0;
  std::size_t since_resum_ = 0;
  std::uint64_t count_ = 0;
};

}  // namespace

KindDescriptor displacement_kind() {
  return kind<DisplacementNode>("signal.displacement",
                                "accelerometer to tip deflection (D.7): integrate, subtract platform velocity, integrate, remove mean");
}

}  // namespace tipcast::signal
