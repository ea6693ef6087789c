#include "tipcast/devices/adc_frame.hpp"

#include <charconv>
#include <cstdio>

namespace tipcast::devices {

namespace {
// CRC-16/CCITT-FALSE one byte at a time: crc = (crc << 8) ^ table[(crc >> 8) ^ byte].
constexpr std::array<std::uint16_t, 256> make_crc_table() {
  std::array<std::uint16_t, 256> t{};
  for (int i = 0; i < 256; ++i) {
    std::uint16_t c = static_cast<std::uint16_t>(i << 8);
    for (int bit = 0; bit < 8; ++bit) c = (c & 0x8000) ? static_cast<std::uint16_t>((c << 1) ^ 0x1021) : static_cast<std::uint16_t>(c << 1);
    t[i] = c;
  }
  return t;
}
constexpr auto kCrcTable = make_crc_table();
}  // namespace

std::uint16_t crc16_ccitt(std::span<const std::uint8_t> bytes) {
  std::uint16_t crc = 0xFFFF;
  for (const std::uint8_t byte : bytes) crc = static_cast<std::uint16_t>((crc << 8) ^ kCrcTable[((crc >> 8) ^ byte) & 0xFF]);
  return crc;
}

namespace {
void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
std::uint16_t get16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t get32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

std::uint8_t xor_of(std::string_view s) {
  std::uint8_t x = 0;
  for (const char c : s) x ^= static_cast<std::uint8_t>(c);
  return x;
}

template <class T>
bool parse_field(std::string_view s, T& out) {
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc{} && end == s.data() + s.size();
}
}  // namespace

std::array<std::uint8_t, kAdcFrameSize> encode_adc_frame(const AdcFrame& f) {
  std::array<std::uint8_t, kAdcFrameSize> b{};
  b[0] = kAdcSync0;
  b[1] = kAdcSync1;
  put16(&b[2], f.seq);
  for (int i = 0; i < 4; ++i) b[4 + i] = static_cast<std::uint8_t>((f.device_us >> (8 * i)) & 0xFF);
  for (int c = 0; c < 3; ++c) put16(&b[8 + 2 * c], f.counts[c]);
  put16(&b[14], crc16_ccitt(std::span(b).subspan(2, 12)));
  return b;
}

std::string format_adc_text(const AdcFrame& f, bool checksum) {
  std::string line = std::to_string(f.seq);
  line.append(",").append(std::to_string(f.device_us));
  for (const auto c : f.counts) line.append(",").append(std::to_string(c));
  if (checksum) {
    char hex[4];
    std::snprintf(hex, sizeof hex, "%02X", xor_of(line));
    line.append("*").append(hex);
  }
  return line;
}

std::optional<AdcFrame> parse_adc_text(std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.remove_suffix(1);
  const auto star = line.find('*');
  std::string_view body = line.substr(0, star);
  if (star != std::string_view::npos) {
    unsigned sum = 0;
    const std::string_view hex = line.substr(star + 1);
    if (hex.size() != 2) return std::nullopt;
    const auto [end, ec] = std::from_chars(hex.data(), hex.data() + 2, sum, 16);
    if (ec != std::errc{} || end != hex.data() + 2 || sum != xor_of(body)) return std::nullopt;
  }
  std::string_view fields[5];
  for (int i = 0; i < 5; ++i) {
    const auto comma = body.find(',');
    if ((i < 4) != (comma != std::string_view::npos)) return std::nullopt;
    fields[i] = body.substr(0, comma);
    body = i < 4 ? body.substr(comma + 1) : std::string_view{};
  }
  AdcFrame f;
  if (!parse_field(fields[0], f.seq) || !parse_field(fields[1], f.device_us)) return std::nullopt;
  for (int c = 0; c < 3; ++c) {
    if (!parse_field(fields[2 + c], f.counts[c])) return std::nullopt;
  }
  return f;
}

void AdcStreamParser::feed(std::span<const std::uint8_t> bytes, std::vector<AdcFrame>& out) {
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  if (format_ == Format::binary) {
    feed_binary(out);
  } else {
    feed_text(out);
  }
}

void AdcStreamParser::feed_binary(std::vector<AdcFrame>& out) {
  std::size_t i = 0;
  const std::size_t n = buffer_.size();
  while (i + kAdcFrameSize <= n) {
    const std::uint8_t* p = buffer_.data() + i;
    if (p[0] != kAdcSync0 || p[1] != kAdcSync1) {
      ++counts_.garbage;
      ++i;
      continue;
    }
    if (get16(p + 14) != crc16_ccitt(std::span(p + 2, 12))) {
      ++counts_.crc_errors;
      ++i;  // a false sync or a damaged frame: hunt again from the next byte
      continue;
    }
    AdcFrame f;
    f.seq = get16(p + 2);
    f.device_us = get32(p + 4);
    for (int c = 0; c < 3; ++c) f.counts[c] = get16(p + 8 + 2 * c);
    out.push_back(f);
    ++counts_.frames;
    i += kAdcFrameSize;
  }
  // Keep an incomplete tail; bytes before a lone sync byte at the end are garbage already counted.
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(i));
}

void AdcStreamParser::feed_text(std::vector<AdcFrame>& out) {
  std::size_t start = 0;
  for (std::size_t i = 0; i < buffer_.size(); ++i) {
    if (buffer_[i] != '\n') continue;
    const std::string_view line(reinterpret_cast<const char*>(buffer_.data() + start), i - start);
    start = i + 1;
    if (discarding_) {  // the end of an overlong line, counted already
      discarding_ = false;
      continue;
    }
    if (line.empty() || line == "\r") continue;
    if (line.size() > kMaxTextLine) {
      ++counts_.garbage;  // too long for a frame, however it was split into reads
    } else if (auto f = parse_adc_text(line)) {
      out.push_back(*f);
      ++counts_.frames;
    } else if (line.find('*') != std::string_view::npos && parse_adc_text(line.substr(0, line.find('*')))) {
      ++counts_.crc_errors;  // well formed, checksum wrong
    } else {
      ++counts_.garbage;
    }
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start));
  // A line longer than any frame can be is garbage: drop it rather than grow without bound,
  // and skip the rest of it up to its '\n' (its tail is no frame).
  if (buffer_.size() > kMaxTextLine) {
    if (!discarding_) ++counts_.garbage;
    discarding_ = true;
    buffer_.clear();
  }
}

SequenceTracker::Result SequenceTracker::feed(std::uint16_t seq) {
  if (!have_) {
    have_ = true;
    last_ = seq;
    return {Kind::first, 0};
  }
  const std::uint16_t diff = static_cast<std::uint16_t>(seq - last_);
  if (diff == 0) return {Kind::duplicate, 0};
  last_ = seq;
  if (diff >= 32768) return {Kind::reset, 0};
  if (diff == 1) return {Kind::next, 0};
  lost_ += diff - 1u;
  return {Kind::gap, static_cast<std::uint64_t>(diff - 1u)};
}

double DeviceTimeUnwrapper::feed(std::uint32_t device_us) {
  if (!have_) {
    have_ = true;
    last_ = device_us;
    total_us_ = 0;
    return 0.0;
  }
  // Unsigned difference: a forward step across the 2^32 wrap is small and positive; a
  // step back (out of order) is negative.
  total_us_ += static_cast<std::int32_t>(device_us - last_);
  last_ = device_us;
  return static_cast<double>(total_us_) * 1e-6;
}

}  // namespace tipcast::devices
