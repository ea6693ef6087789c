// Cost per accelerometer sample of the fusion and the prediction (issue 6 goal: 100 ns for
// EKF type 4 with the 0.15 s horizon). Each iteration is one 11 kHz sample: the time update
// with a fill (type 4's model in place of camera data), every 183rd sample a camera frame
// 0.097 s late applied at its capture time, and the prediction Phi(h) x + S from the
// sliding horizon sum (advanced once per 1 ms grid step).
#include <benchmark/benchmark.h>

#include <cmath>

#include "tipcast/fusion/tip_ekf.hpp"
#include "tipcast/predict/horizon.hpp"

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

}  // namespace

BENCHMARK_MAIN();
