// Cost per sample of the encoder odometry (D.10) and of X4 quadrature decoding: the rig's
// encoder streams at 1 kHz, raw A/B levels would come far faster.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "tipcast/odometry/encoder.hpp"

namespace {

using namespace tipcast::odometry;

void BM_EncoderOdometry(benchmark::State& state) {
  EncoderOdometry odometry;
  std::int64_t k = 0;
  for (auto _ : state) {
    ++k;
    // About 0.12 m/s: a count every 0.76 ms at 2248.8 counts per 0.204 m.
    benchmark::DoNotOptimize(odometry.add(static_cast<double>(k) * 1e-3, (k * 4) / 3));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncoderOdometry);

void BM_QuadratureX4(benchmark::State& state) {
  QuadratureDecoder decoder(Decoding::x4);
  static constexpr bool kA[4] = {false, true, true, false}, kB[4] = {false, false, true, true};
  std::int64_t k = 0;
  for (auto _ : state) {
    ++k;
    benchmark::DoNotOptimize(decoder.add(kA[k & 3], kB[k & 3]));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_QuadratureX4);

}  // namespace

BENCHMARK_MAIN();
