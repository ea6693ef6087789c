// Cost per accelerometer sample of the fusion and the prediction (issue 6 goal: 100 ns for
// EKF type 4 with the 0.15 s horizon). Each iteration is one 11 kHz sample: the time update
// with a fill (type 4's model in place of camera data), every 183rd sample a camera frame
// 0.097 s late applied at its capture time, and the prediction Phi(h) x + S from the
// sliding horizon sum (advanced once per 1 ms grid step).
#include <benchmark/benchmark.h>

#include <cmath>

#include "tipcast/fusion/tip_ekf.hpp"
#include "tipcast/predict/horizon.hpp"
#include "tipcast/predict/modal_filter.hpp"

namespace {

using namespace tipcast;

void BM_FusionType4PlusPrediction(benchmark::State& state) {
  fusion::TipEkf ekf;
  predict::BeamHorizonParams hp;
  hp.kappa = 4.5;
  predict::BeamHorizon horizon(hp);
  horizon.reset(std::deque<double>(horizon.steps(), 0.0));
  const predict::Mat2 phi = horizon.transition(horizon.horizon());
  const Time step = 90'909;
  std::int64_t k = 0;
  double sink = 0;
  ekf.step(0, 0.0);
  for (auto _ : state) {
    ++k;
    const double u = std::sin(1e-3 * static_cast<double>(k));
    ekf.step(k * step, u, 0.001, 1.6e-4);
    if (k % 183 == 0 && k > 1100) ekf.camera((k - 1067) * step, 0.002, 1.44e-6);
    if (k % 11 == 0) horizon.advance(0.1 * u);
    const predict::Vec2 x = phi * ekf.state() + horizon.forcing();
    sink += x(0);
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FusionType4PlusPrediction);

void BM_FusionType5Only(benchmark::State& state) {
  fusion::TipEkf ekf;
  const Time step = 90'909;
  std::int64_t k = 0;
  ekf.step(0, 0.0);
  for (auto _ : state) {
    ++k;
    ekf.step(k * step, std::sin(1e-3 * static_cast<double>(k)));
    if (k % 183 == 0 && k > 1100) ekf.camera((k - 1067) * step, 0.002, 1.44e-6);
  }
  benchmark::DoNotOptimize(ekf.state());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FusionType5Only);

// predict.modal per accelerometer sample: the sample summed into its 2 ms step; every 22nd
// sample the step (11-state EKF) and the 0.15 s prediction; every 183rd a camera frame
// 0.097 s late, replaying the steps since its capture.
void BM_ModalPerAccelSample(benchmark::State& state) {
  predict::ModalFilterParams p;
  p.step = 2e-3;
  predict::ModalFilter filter(p);
  const auto voltage = [](double t) { return t > 1.0 ? 2.68 : 0.0; };
  const double dt = 1.0 / 11000;
  std::int64_t k = 0;
  double sum = 0, sink = 0, variance = 0;
  int n = 0, steps = 0;
  for (auto _ : state) {
    ++k;
    const double t = static_cast<double>(k) * dt;
    sum += 0.3 * std::sin(16.0 * t);
    ++n;
    if (k % 22 == 0) {
      ++steps;
      const double mean = sum / n, encoder = 0.05 * t;
      filter.step(steps * p.step, voltage(t), &mean, &encoder);
      sink += filter.predict(0.15, voltage, &variance);
      sum = 0;
      n = 0;
    }
    if (k % 183 == 0 && t > 0.2) filter.camera(t - 0.097, 0.002 * std::sin(16.0 * (t - 0.097)));
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ModalPerAccelSample);

}  // namespace

BENCHMARK_MAIN();
