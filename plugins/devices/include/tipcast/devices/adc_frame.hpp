// The serial ADC link (devices.serial_adc): a microcontroller samples the accelerometer's
// three axes and streams them over USB serial, in one of two documented forms.
//
// Binary frame, 16 bytes, multi-byte fields little-endian:
//
//   offset  size  field
//   0       2     sync: 0xA5 0x5A
//   2       2     seq: frame counter, +1 per frame, wraps at 65536
//   4       4     device time of the sample, microseconds of the device's own clock,
//                 wraps at 2^32 (71.6 minutes)
//   8       2     channel 0 (x), raw ADC counts
//   10      2     channel 1 (y)
//   12      2     channel 2 (z)
//   14      2     CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final
//                 xor) of bytes 2..13
//
// Text form, one frame per line (ASCII, '\n' or "\r\n"):
//
//   seq,device_us,ch0,ch1,ch2*HH
//
// decimal fields as above; "*HH" is optional: two hex digits, the XOR of every character
// before the '*' (as in NMEA 0183), checked when present.
//
// The stream parser finds frames in arbitrary chunks of bytes: it hunts for the sync
// word, checks the CRC and, on a mismatch, resumes the hunt one byte after the false
// sync, so a corrupted or torn frame costs that frame alone.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tipcast::devices {

struct AdcFrame {
  std::uint16_t seq = 0;
  std::uint32_t device_us = 0;
  std::array<std::uint16_t, 3> counts{};
};

constexpr std::size_t kAdcFrameSize = 16;
constexpr std::uint8_t kAdcSync0 = 0xA5, kAdcSync1 = 0x5A;

/// CRC-16/CCITT-FALSE ("123456789" gives 0x29B1).
std::uint16_t crc16_ccitt(std::span<const std::uint8_t> bytes);

/// The 16-byte binary frame.
std::array<std::uint8_t, kAdcFrameSize> encode_adc_frame(const AdcFrame& frame);
/// One text line, without the line end; `checksum` appends "*HH".
std::string format_adc_text(const AdcFrame& frame, bool checksum = true);
/// Parses one text line (line end removed). Nothing for garbage or a checksum mismatch.
std::optional<AdcFrame> parse_adc_text(std::string_view line);

/// What the parser found in the bytes fed to it.
struct AdcParseCounts {
  std::uint64_t frames = 0;       ///< good frames
  std::uint64_t crc_errors = 0;   ///< binary: sync found, CRC wrong; text: checksum wrong
  std::uint64_t garbage = 0;      ///< binary: bytes skipped hunting for sync; text: bad lines
};

/// Incremental parser of the byte stream, binary or text.
class AdcStreamParser {
 public:
  enum class Format : std::uint8_t { binary, text };
  explicit AdcStreamParser(Format format) : format_(format) {}
  /// Feeds bytes; appends the complete good frames to `out`.
  void feed(std::span<const std::uint8_t> bytes, std::vector<AdcFrame>& out);
  /// Drops a partial frame (after a reconnect).
  void reset() {
    buffer_.clear();
    discarding_ = false;
  }
  const AdcParseCounts& counts() const { return counts_; }

 private:
  void feed_binary(std::vector<AdcFrame>& out);
  void feed_text(std::vector<AdcFrame>& out);
  /// Longest text line taken for a frame (a frame is at most 38 characters); a longer one
  /// is one garbage line, whether it arrived in one read or in many.
  static constexpr std::size_t kMaxTextLine = 256;
  Format format_;
  std::vector<std::uint8_t> buffer_;
  bool discarding_ = false;  ///< text: inside a line found overlong, until its '\n'
  AdcParseCounts counts_;
};

/// Unwraps the 16-bit sequence numbers and counts the frames lost between them.
class SequenceTracker {
 public:
  enum class Kind : std::uint8_t { first, next, gap, duplicate, reset };
  struct Result {
    Kind kind = Kind::first;
    std::uint64_t lost = 0;  ///< frames missing before this one (Kind::gap)
  };
  /// A jump of 32768 or more (forwards or back) is taken as a restart of the device.
  Result feed(std::uint16_t seq);
  std::uint64_t lost() const { return lost_; }
  void reset() { have_ = false; }

 private:
  bool have_ = false;
  std::uint16_t last_ = 0;
  std::uint64_t lost_ = 0;
};

/// Unwraps the device's 32-bit microsecond clock into seconds since its first sample.
class DeviceTimeUnwrapper {
 public:
  double feed(std::uint32_t device_us);
  void reset() { have_ = false; }

 private:
  bool have_ = false;
  std::uint32_t last_ = 0;
  std::int64_t total_us_ = 0;
};

}  // namespace tipcast::devices
