// The simulated rig's truth dynamics (issue 4): simulated seconds per wall second at the
// default settings (2.68 V step, 50 us RK4, two beam modes), sampled at the truth rate.
#include <benchmark/benchmark.h>

#include "tipcast/rig/mflm_rig.hpp"

namespace {

void BM_RigTruth(benchmark::State& state) {
  const tipcast::rig::RigParams params;
  double simulated = 0.0;
  for (auto _ : state) {
    tipcast::rig::MflmRig rig(params, tipcast::rig::step_voltage(2.68, 1.0, 10.0));
    const tipcast::Time end = tipcast::seconds_to_time(25.0);
    for (tipcast::Time t = 0; t <= end; t += 500'000) {  // 2 kHz truth
      rig.advance_to(t);
      benchmark::DoNotOptimize(rig.sample(t));
    }
    simulated += 25.0;
  }
  // Reported as items: simulated seconds; items_per_second = realtime factor.
  state.SetItemsProcessed(static_cast<std::int64_t>(simulated));
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RigTruth)->Unit(benchmark::kMillisecond);

}  // namespace
