// Per-item costs on the device threads: at 11 kHz the ADC link has 91 us per frame; these
// show how little of it parsing, the clock fit and the hand-over take.
#include <benchmark/benchmark.h>

#include <thread>
#include <vector>

#include "tipcast/devices/adc_frame.hpp"
#include "tipcast/devices/arduino_protocol.hpp"
#include "tipcast/devices/clock_mapper.hpp"
#include "tipcast/devices/device_thread.hpp"

namespace {

using namespace tipcast::devices;

/// Binary frames parsed from 16 KB reads (CRC checked), per frame.
void BM_AdcParseBinary(benchmark::State& state) {
  std::vector<std::uint8_t> stream;
  for (int k = 0; k < 1024; ++k) {
    const auto b = encode_adc_frame(AdcFrame{static_cast<std::uint16_t>(k), static_cast<std::uint32_t>(k * 91),
                                             {static_cast<std::uint16_t>(k % 4096), 2048, 2800}});
    stream.insert(stream.end(), b.begin(), b.end());
  }
  AdcStreamParser parser(AdcStreamParser::Format::binary);
  std::vector<AdcFrame> out;
  out.reserve(1024);
  for (auto _ : state) {
    out.clear();
    parser.feed(stream, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * 1024);
}
BENCHMARK(BM_AdcParseBinary);

/// Text lines parsed (checksum checked), per frame.
void BM_AdcParseText(benchmark::State& state) {
  std::string text;
  for (int k = 0; k < 1024; ++k) {
    text += format_adc_text(AdcFrame{static_cast<std::uint16_t>(k), static_cast<std::uint32_t>(k * 91), {1234, 2048, 2800}});
    text += "\r\n";
  }
  const std::vector<std::uint8_t> stream(text.begin(), text.end());
  AdcStreamParser parser(AdcStreamParser::Format::text);
  std::vector<AdcFrame> out;
  out.reserve(1024);
  for (auto _ : state) {
    out.clear();
    parser.feed(stream, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * 1024);
}
BENCHMARK(BM_AdcParseText);

/// One pair added to the clock fit at 11 kHz (a refit of 240 blocks every 0.25 s included).
void BM_ClockMapperAdd(benchmark::State& state) {
  ClockMapper m;
  std::int64_t k = 0;
  for (auto _ : state) {
    const double d = static_cast<double>(k) / 11000.0;
    m.add(d, 1000.0 + d * 0.999 + 1e-4 * static_cast<double>(k % 7));
    benchmark::DoNotOptimize(m.to_host(d));
    ++k;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ClockMapperAdd);

/// One encoder line parsed and decoded.
void BM_EncoderLine(benchmark::State& state) {
  const char* lines[4] = {"0,0", "1,0", "1,1", "0,1"};
  QuadratureDecoder q(Decoding::x2);
  int i = 0;
  for (auto _ : state) {
    const auto levels = parse_encoder_line(lines[i++ & 3]);
    benchmark::DoNotOptimize(q.feed(*levels));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncoderLine);

/// Hand-over of one item from a device thread to the node (push, then the node's take of a
/// batch of 11, as one USB packet of ADC frames), without a waker.
void BM_HandoffPushTake(benchmark::State& state) {
  Handoff<AdcFrame> h;
  for (auto _ : state) {
    for (int i = 0; i < 11; ++i) h.push(AdcFrame{});
    benchmark::DoNotOptimize(h.take());
  }
  state.SetItemsProcessed(state.iterations() * 11);
}
BENCHMARK(BM_HandoffPushTake);

}  // namespace

BENCHMARK_MAIN();
