// The cost of one message hop through a chain of pass-through nodes in fast mode, and
// the heap allocations per message on that path (goal: <= 50 ns per hop, no allocation
// for fixed-size payloads).
//
//   basic.signal --> basic.gain --> basic.gain --> ... (CHAIN gains)
//
// ns_per_hop divides the run's time by messages x (CHAIN + 1) deliveries-or-wakes;
// compare chains of different lengths for the marginal cost of one more hop.
#include <filesystem>
#include <fstream>

#include <benchmark/benchmark.h>

#include "tipcast/loader.hpp"
#include "tipcast/runtime.hpp"

#include "alloc_counter.hpp"

namespace {

std::string write_chain(int chain, double rate_hz, double duration_s) {
  const auto path = std::filesystem::temp_directory_path() / ("tipcast_bench_chain_" + std::to_string(chain) + ".yaml");
  std::ofstream out(path);
  out << "name: chain\nclock: fast\nduration: " << duration_s << "\nnodes:\n";
  out << "  src: {kind: basic.signal, params: {shape: constant, amplitude: 1.0, rate: " << rate_hz << "}}\n";
  std::string prev = "src/out";
  for (int i = 0; i < chain; ++i) {
    out << "  g" << i << ": {kind: basic.gain, inputs: {in: " << prev << "}}\n";
    prev = std::string("g").append(std::to_string(i)).append("/out");
  }
  return path.string();
}

void BM_MessageHop(benchmark::State& state) {
  const int chain = static_cast<int>(state.range(0));
  setenv("TIPCAST_PLUGIN_PATH", TIPCAST_PLUGIN_DIR, 1);
  const double rate = 1e6, duration = 0.2;  // 200k messages per run
  const std::string file = write_chain(chain, rate, duration);
  std::uint64_t messages = 0, allocations = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto loaded = tipcast::load_pipeline_graph(file, {});
    tipcast::RunOptions options;
    options.duration = tipcast::seconds_to_time(duration);
    auto runtime = std::make_unique<tipcast::Runtime>(std::move(loaded.graph), options);
    const auto before = tipcast_bench::allocations();
    state.ResumeTiming();
    const auto result = runtime->run();
    state.PauseTiming();
    allocations += tipcast_bench::allocations() - before;
    messages += result.nodes.front().out;
    runtime.reset();
    state.ResumeTiming();
  }
  const double hops = static_cast<double>(messages) * (chain + 1);
  // Seconds per hop (kIsRate|kInvert); the console shows it with an SI prefix, e.g. "25n".
  state.counters["s_per_hop"] =
      benchmark::Counter(hops, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["allocs_per_msg"] = static_cast<double>(allocations) / static_cast<double>(messages);
  state.SetItemsProcessed(static_cast<std::int64_t>(hops));
}

}  // namespace

BENCHMARK(BM_MessageHop)->Arg(1)->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
