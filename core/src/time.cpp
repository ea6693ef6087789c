#include "tipcast/time.hpp"

#include <cmath>
#include <cstdio>

namespace tipcast {

Time seconds_to_time(double seconds) { return static_cast<Time>(std::llround(seconds * 1e9)); }

std::string format_time(Time t) {
  const bool negative = t < 0;
  // Work on the magnitude as unsigned so that INT64_MIN does not overflow.
  const auto magnitude = negative ? 0ULL - static_cast<unsigned long long>(t) : static_cast<unsigned long long>(t);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%s%llu.%09llu", negative ? "-" : "", magnitude / 1'000'000'000ULL,
                magnitude % 1'000'000'000ULL);
  return buf;
}

std::optional<Time> parse_time(std::string_view text) {
  if (text.empty()) return std::nullopt;
  std::size_t i = 0;
  bool negative = false;
  if (text[i] == '-' || text[i] == '+') {
    negative = text[i] == '-';
    ++i;
  }
  constexpr long long kMaxSeconds = 9'000'000'000LL;  // ~285 years: far beyond any run
  long long whole = 0;
  std::size_t digits = 0;
  while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
    whole = whole * 10 + (text[i] - '0');
    if (whole > kMaxSeconds) return std::nullopt;
    ++i;
    ++digits;
  }
  long long frac = 0;
  int frac_digits = 0;
  bool round_up = false;
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
      if (frac_digits < 9) {
        frac = frac * 10 + (text[i] - '0');
        ++frac_digits;
      } else if (frac_digits == 9) {
        round_up = text[i] >= '5';
        ++frac_digits;
      }
      ++i;
      ++digits;
    }
  }
  if (digits == 0 || i != text.size()) return std::nullopt;
  for (int k = std::min(frac_digits, 9); k < 9; ++k) frac *= 10;
  Time t = whole * kNanosPerSecond + frac + (round_up ? 1 : 0);
  return negative ? -t : t;
}

}  // namespace tipcast
