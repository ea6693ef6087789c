// The camera-delay goal on the rig's default scenario (issue 5): the 2.68 V step of 10 s from
// 1 s with no payload, the rig's tip accelerometer processed as the pipelines do
// (calibration, centred moving average, displacement with the platform velocity), and the
// rig's tip-LED camera timing with an ideal tracker (the mean tip deflection over each
// frame's blur instants, plus a pixel of noise), placed at each frame's arrival t_avail.
// The estimated delay must lie within 3 ms of the camera's true mean lag, mean(t_avail - t).
//
// The camera frames here are not rendered and tracked (vision.led_tracker does that); this
// checks the signal processing alone against the rig's own timing.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "tipcast/rig/accelerometer.hpp"
#include "tipcast/rig/led_camera.hpp"
#include "tipcast/rig/mflm_rig.hpp"
#include "tipcast/signal/accel_calibration.hpp"
#include "tipcast/signal/delay_estimator.hpp"
#include "tipcast/signal/integrator.hpp"
#include "tipcast/signal/smoothing.hpp"

namespace {

using namespace tipcast;
using namespace tipcast::signal;

struct RigRun {
  std::vector<double> t, ax_volts, tip_w, base_v;  // at 11 kHz
};

RigRun simulate(double span, std::uint64_t seed) {
  rig::RigParams p;
  rig::MflmRig r(p, rig::step_voltage(2.68, 1.0, 10.0));
  rig::AccelerometerParams ap;
  rig::Accelerometer acc(ap, seed);
  RigRun out;
  const auto n = static_cast<std::int64_t>(span * ap.rate);
  for (std::int64_t k = 0; k <= n; ++k) {
    const Time t = std::llround(static_cast<double>(k) * 1e9 / ap.rate);
    r.advance_to(t);
    const rig::RigTruth s = r.sample(t);
    out.t.push_back(time_to_seconds(t));
    out.ax_volts.push_back(acc.sample(rig::tip_specific_force(s, p.gravity))[0]);
    out.tip_w.push_back(s.tip_w);
    out.base_v.push_back(s.base_v);
  }
  return out;
}

double interpolate(const std::vector<double>& t, const std::vector<double>& v, double at) {
  const auto it = std::lower_bound(t.begin(), t.end(), at);
  if (it == t.begin()) return v.front();
  if (it == t.end()) return v.back();
  const auto i = static_cast<std::size_t>(it - t.begin());
  return v[i - 1] + (v[i] - v[i - 1]) * (at - t[i - 1]) / (t[i] - t[i - 1]);
}

TEST(RigDelay, EstimateWithin3msOfTheCamerasMeanLag) {
  const double span = 12.0;
  const RigRun run = simulate(span, 1);

  // Reference: eq. 3.1, a centred 51-sample moving average (stamped at its centre, so no
  // lag), the platform velocity at 1 kHz held (an ideal encoder), D.7's double integration.
  const AccelCalibration cal;
  MovingAverage avg(51);
  Integrator position(IntegrationRule::trapezoidal);
  std::vector<Integrator::Output> buf;
  std::vector<double> ref_t, ref_w;
  double rate = 0, last_v = 0, last_a = 0, last_t = 0;
  bool started = false;
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    if (!avg.push(cal.to_accel(0, run.ax_volts[k]))) continue;
    const std::size_t c = k - 25;  // the centre sample
    const double t = run.t[c], a = avg.value();
    const double v = run.base_v[c - c % 11];  // 1 kHz samples, held
    if (started) rate += (v - last_v) - 0.5 * (t - last_t) * (last_a + a);
    started = true;
    last_v = v, last_a = a, last_t = t;
    buf.clear();
    position.push(t, rate, buf);
    ref_t.push_back(t);
    ref_w.push_back(buf.back().y);
  }

  // The camera: the rig's frame timing; an ideal tracker's deflection (mean over the blur).
  rig::LedCamera cam(rig::LedCameraParams{}, 1);
  std::mt19937_64 gen(4);
  std::normal_distribution<double> pixel(0.0, 1.0 / 2602.0);
  struct Frame {
    double t, t_avail, w;
  };
  std::vector<Frame> frames;
  while (time_to_seconds(cam.next().available) < span - 0.05) {
    const auto& f = cam.next();
    if (!f.dropped) {
      double w = 0;
      for (Time b : f.blur_times) w += interpolate(run.t, run.tip_w, time_to_seconds(b));
      frames.push_back({time_to_seconds(f.mid), time_to_seconds(f.available), w / f.blur_times.size() + pixel(gen)});
    }
    cam.advance();
  }
  ASSERT_GT(frames.size(), 500u);

  DelayEstimator est;  // defaults: 0 to 0.25 s, 0.5 ms grid, 4 s window, k = 0.5, detrend 0.3 s
  std::size_t next = 0;
  double lag_sum = 0, worst = 0;
  for (std::size_t k = 0; k < ref_t.size(); ++k) {
    while (next < frames.size() && frames[next].t_avail <= ref_t[k]) {
      est.add_measurement(frames[next].t_avail, frames[next].w);
      lag_sum += frames[next].t_avail - frames[next].t;
      ++next;
    }
    est.add_reference(ref_t[k], ref_w[k]);
    est.update();
    // Every 0.1 s from 2.5 s (1.5 s after the step starts the vibration) to the end.
    if (ref_t[k] >= 2.5 && k % 1100 == 0) {
      const auto e = est.estimate();
      ASSERT_TRUE(e) << ref_t[k];
      worst = std::max(worst, std::fabs(e->delay - 0.097));
    }
  }
  const double true_lag = lag_sum / static_cast<double>(next);
  EXPECT_NEAR(true_lag, 0.097, 1e-3);
  const auto e = est.estimate();
  ASSERT_TRUE(e);
  std::printf("estimated delay %.4f s, true mean lag %.4f s, peak %.3f over %zu frames; worst from 2.5 s: %.4f s off 0.097\n",
              e->delay, true_lag, e->peak, e->samples, worst);
  EXPECT_NEAR(e->delay, true_lag, 0.003);
  EXPECT_LT(worst, 0.003);
}

}  // namespace
