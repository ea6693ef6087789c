#include "tipcast/devices/arduino_protocol.hpp"

#include <cmath>
#include <cstdlib>

#include "tipcast/sdk/text.hpp"

namespace tipcast::devices {

namespace {
std::optional<bool> level(std::string_view s) {
  s = trim(s);
  if (s == "0") return false;
  if (s == "1") return true;
  return std::nullopt;
}
}  // namespace

std::optional<EncoderLevels> parse_encoder_line(std::string_view line) {
  const auto comma = line.find(',');
  if (comma == std::string_view::npos) return std::nullopt;
  const auto a = level(line.substr(0, comma));
  const auto b = level(line.substr(comma + 1));
  if (!a || !b) return std::nullopt;
  return EncoderLevels{*a, *b};
}

int arduino_pwm(int digit) { return digit * 28 + 3; }

double arduino_digit_voltage(int digit, double supply) { return supply * arduino_pwm(digit) / 255.0; }

int arduino_digit_for(double voltage, double supply) {
  const double v = std::abs(voltage);
  if (v == 0.0) return 0;
  int best = 0;
  for (int d = 1; d <= 9; ++d) {
    if (std::abs(arduino_digit_voltage(d, supply) - v) < std::abs(arduino_digit_voltage(best, supply) - v)) best = d;
  }
  return best;
}

QuadratureDecoder::Step QuadratureDecoder::feed(EncoderLevels now) {
  if (!have_last_) {
    have_last_ = true;
    last_ = now;
    return Step::first;
  }
  const EncoderLevels before = last_;
  last_ = now;
  const bool a_changed = before.a != now.a, b_changed = before.b != now.b;
  if (!a_changed && !b_changed) return Step::none;
  if (a_changed && b_changed) {
    ++skipped_;
    return Step::skipped;
  }
  // Forward (A leads B): A rises while B is low, falls while B is high; B rises while A
  // is high, falls while A is low.
  int delta = 0;
  if (a_changed) {
    delta = (now.a != now.b) ? +1 : -1;
  } else if (decoding_ == Decoding::x4) {
    delta = (now.a == now.b) ? +1 : -1;
  }
  if (delta == 0) return Step::none;
  count_ += delta;
  return Step::counted;
}

}  // namespace tipcast::devices
