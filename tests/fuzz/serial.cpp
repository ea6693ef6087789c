// Target "serial": the bytes a serial port delivers to the devices plugin, in the chunks a
// read happens to return, through its decoders (plugins/devices):
//   mode 0  devices.arduino_motor: LineSplitter -> parse_encoder_line -> QuadratureDecoder
//   mode 1  devices.serial_adc, binary frames (sync, CRC-16): AdcStreamParser
//   mode 2  devices.serial_adc, text frames ("seq,us,ch0,ch1,ch2*HH"): AdcStreamParser
// then SequenceTracker and DeviceTimeUnwrapper on the frames, as the node does.
//
// Input: byte 0 picks the mode (mod 3), byte 1 seeds the chunk sizes (1 to 64 bytes), the
// rest is the stream.
//
// Properties beyond "no crash":
//   - Arduino: one line per '\n', each the bytes before it (cut at 64 and flagged overlong),
//     reported at the index of its '\n' in its chunk; at most 64 bytes held; a parsed line
//     reads back from its canonical form; the count moves by at most 1 per line;
//   - ADC: feeding the stream in chunks finds exactly the frames (and counts) feeding it
//     at once does; never more bytes in frames and skips than were fed (binary); each
//     frame re-encodes to a frame the parser accepts, and text frames read back from
//     their formatted line.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "fuzz_target.hpp"
#include "tipcast/devices/adc_frame.hpp"
#include "tipcast/devices/arduino_protocol.hpp"

namespace tipcast_fuzz {

namespace {

using namespace tipcast::devices;

/// Chunk sizes from a seed: 1..64 bytes, deterministic.
std::vector<std::span<const std::uint8_t>> chunks_of(std::span<const std::uint8_t> stream, std::uint8_t seed) {
  std::vector<std::span<const std::uint8_t>> out;
  std::uint32_t state = seed * 2654435761u + 1;
  std::size_t at = 0;
  while (at < stream.size()) {
    state = state * 1664525u + 1013904223u;
    const std::size_t n = std::min<std::size_t>(stream.size() - at, 1 + (state >> 26));
    out.push_back(stream.subspan(at, n));
    at += n;
  }
  return out;
}

void arduino(std::span<const std::uint8_t> stream, std::uint8_t seed) {
  // The lines as they are in the stream.
  std::vector<std::string> expected;
  std::string cur;
  for (const std::uint8_t b : stream) {
    if (b == '\n') {
      expected.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(static_cast<char>(b));
    }
  }
  LineSplitter splitter(64);
  QuadratureDecoder x2(Decoding::x2), x4(Decoding::x4);
  std::size_t lines = 0;
  for (const auto chunk : chunks_of(stream, seed)) {
    splitter.feed(chunk, [&](std::string_view line, bool overlong, std::size_t end) {
      FUZZ_CHECK(end < chunk.size() && chunk[end] == '\n');
      FUZZ_CHECK(lines < expected.size());
      const std::string& want = expected[lines];
      FUZZ_CHECK(overlong == (want.size() > 64));
      FUZZ_CHECK(line == std::string_view(want).substr(0, 64));
      ++lines;
      const auto levels = overlong ? std::nullopt : parse_encoder_line(line);
      if (!levels) return;
      const std::string canonical = std::string(levels->a ? "1" : "0") + "," + (levels->b ? "1" : "0") + "\r";
      const auto again = parse_encoder_line(canonical);
      FUZZ_CHECK(again && again->a == levels->a && again->b == levels->b);
      for (QuadratureDecoder* d : {&x2, &x4}) {
        const auto before = d->count();
        d->feed(*levels);
        FUZZ_CHECK(std::abs(d->count() - before) <= 1);
      }
    });
    FUZZ_CHECK(splitter.pending() <= 64);
  }
  FUZZ_CHECK(lines == expected.size());
  FUZZ_CHECK(std::abs(x4.count()) <= static_cast<std::int64_t>(lines));
  FUZZ_CHECK(x2.skipped() == x4.skipped() && x2.skipped() <= lines);
}

bool same(const AdcFrame& a, const AdcFrame& b) {
  return a.seq == b.seq && a.device_us == b.device_us && a.counts == b.counts;
}

void adc(std::span<const std::uint8_t> stream, std::uint8_t seed, AdcStreamParser::Format format) {
  AdcStreamParser whole(format), chunked(format);
  std::vector<AdcFrame> at_once, in_chunks;
  whole.feed(stream, at_once);
  for (const auto chunk : chunks_of(stream, seed)) {
    chunked.feed(chunk, in_chunks);
  }
  FUZZ_CHECK(at_once.size() == in_chunks.size());
  for (std::size_t i = 0; i < at_once.size(); ++i) FUZZ_CHECK(same(at_once[i], in_chunks[i]));
  const AdcParseCounts& a = whole.counts();
  const AdcParseCounts& b = chunked.counts();
  FUZZ_CHECK(a.frames == at_once.size() && b.frames == in_chunks.size());
  FUZZ_CHECK(a.crc_errors == b.crc_errors && a.garbage == b.garbage);

  const auto newlines = static_cast<std::uint64_t>(std::count(stream.begin(), stream.end(), '\n'));
  if (format == AdcStreamParser::Format::binary) {
    FUZZ_CHECK(a.frames * kAdcFrameSize + a.garbage + a.crc_errors <= stream.size());
  } else {
    FUZZ_CHECK(a.frames + a.crc_errors <= newlines);
  }
  SequenceTracker seq;
  DeviceTimeUnwrapper clock;
  std::uint64_t lost = 0;
  for (const AdcFrame& f : at_once) {
    if (format == AdcStreamParser::Format::binary) {
      const auto bytes = encode_adc_frame(f);
      AdcStreamParser again(format);
      std::vector<AdcFrame> out;
      again.feed(bytes, out);
      FUZZ_CHECK(out.size() == 1 && same(out[0], f));
    } else {
      for (const bool checksum : {true, false}) {
        const auto back = parse_adc_text(format_adc_text(f, checksum));
        FUZZ_CHECK(back && same(*back, f));
      }
    }
    lost += seq.feed(f.seq).lost;
    FUZZ_CHECK(std::isfinite(clock.feed(f.device_us)));
  }
  FUZZ_CHECK(lost == seq.lost());
}

}  // namespace

int serial(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const std::span<const std::uint8_t> stream(data + 2, size - 2);
  switch (data[0] % 3) {
    case 0: arduino(stream, data[1]); break;
    case 1: adc(stream, data[1], AdcStreamParser::Format::binary); break;
    default: adc(stream, data[1], AdcStreamParser::Format::text); break;
  }
  return 0;
}

}  // namespace tipcast_fuzz
