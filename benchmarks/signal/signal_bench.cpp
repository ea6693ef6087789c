// Per-sample cost of each filter of the signal family on the 11 kHz accelerometer stream
// (issue 5): one axis of noisy acceleration through the library's streaming filters at the
// sizes the thesis pipelines use; items_per_second is samples per second, so 1e9 / it is the
// cost of one sample in ns and it / 11000 the number of axes one core could keep up with.
// The delay estimator is timed per camera frame (about 60 per second), its unit of work.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "tipcast/signal/butterworth.hpp"
#include "tipcast/signal/delay_estimator.hpp"
#include "tipcast/signal/integrator.hpp"
#include "tipcast/signal/smoothing.hpp"
#include "tipcast/signal/walking_bias.hpp"

namespace {

using namespace tipcast::signal;

const std::vector<double>& samples() {
  static const std::vector<double> x = [] {
    std::mt19937_64 gen(1);
    std::normal_distribution<double> n(0.0, 0.55);  // 3.36 m/s^2 peak to peak at 11 kHz
    std::vector<double> v(1 << 16);
    for (std::size_t k = 0; k < v.size(); ++k) v[k] = 9.81 + 2 * std::sin(k * 2e-3) + n(gen);
    return v;
  }();
  return x;
}

template <class F>
void run(benchmark::State& state, F&& step) {
  const auto& x = samples();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(step(x[k]));
    k = (k + 1) & (x.size() - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Lowpass(benchmark::State& state) {
  SosFilter f(design_butterworth_lowpass(static_cast<int>(state.range(0)), 22, 11000));
  run(state, [&](double v) { return f.step(v); });
}
BENCHMARK(BM_Lowpass)->Arg(2)->Arg(4);

void BM_MovingAverage(benchmark::State& state) {
  MovingAverage f(static_cast<std::size_t>(state.range(0)));
  run(state, [&](double v) { return f.push(v) ? f.value() : 0.0; });
}
BENCHMARK(BM_MovingAverage)->Arg(50);

void BM_SavitzkyGolay(benchmark::State& state) {
  WindowFir f(savitzky_golay_coefficients(static_cast<std::size_t>(state.range(0)), 2, EvalPoint::centred));
  run(state, [&](double v) { return f.push(v) ? f.value() : 0.0; });
}
BENCHMARK(BM_SavitzkyGolay)->Arg(51);

void BM_Lowess(benchmark::State& state) {
  WindowFir f(lowess_coefficients(static_cast<std::size_t>(state.range(0)), EvalPoint::centred));
  run(state, [&](double v) { return f.push(v) ? f.value() : 0.0; });
}
BENCHMARK(BM_Lowess)->Arg(50);

void BM_LowessRobust(benchmark::State& state) {
  SampleWindow ring(50);
  std::vector<double> y(50), scratch;
  const int iterations = static_cast<int>(state.range(0));
  run(state, [&](double v) {
    ring.push(v);
    if (!ring.full()) return 0.0;
    for (std::size_t i = 0; i < 50; ++i) y[i] = ring[i];
    return robust_lowess(y, EvalPoint::centred, iterations, scratch);
  });
}
BENCHMARK(BM_LowessRobust)->Arg(2)->Arg(5);

void BM_WalkingBias(benchmark::State& state) {
  WalkingBiasRemover r;
  std::vector<double> block;
  run(state, [&](double v) { return r.push(v, block) ? block.back() : 0.0; });
}
BENCHMARK(BM_WalkingBias);

void BM_Integrator(benchmark::State& state) {
  Integrator in(static_cast<IntegrationRule>(state.range(0)));
  std::vector<Integrator::Output> out;
  double t = 0;
  run(state, [&](double v) {
    out.clear();
    in.push(t += 1.0 / 11000, v, out);
    return out.empty() ? 0.0 : out.back().y;
  });
}
BENCHMARK(BM_Integrator)->Arg(0)->Arg(1)->Arg(2)->ArgNames({"rule"});

void BM_DelayEstimatorFrame(benchmark::State& state) {
  // Default grid (0 to 0.25 s in 0.5 ms: 501 lags), the reference at 11 kHz; one frame per
  // iteration, with the 183 reference samples that arrive between two 60 fps frames.
  DelayEstimator est;
  double t = 0, s = 0;
  auto z = [](double u) { return 0.01 * std::sin(2 * 3.14159 * 3.1 * u); };
  for (; t < 1.0; t += 1.0 / 11000) est.add_reference(t, z(t));
  for (auto _ : state) {
    for (int i = 0; i < 183; ++i, t += 1.0 / 11000) est.add_reference(t, z(t));
    s = t - 0.2;
    est.add_measurement(s, z(s - 0.097));
    benchmark::DoNotOptimize(est.estimate());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DelayEstimatorFrame)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
