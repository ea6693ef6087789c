// Randomness of the rig's sensor emulators: one generator per sensor, each seeded from the
// node's seed and the sensor's own tag, so that adding a sensor (or drawing more numbers in
// one) never changes another sensor's errors. The Gaussian is computed here from the raw
// 64-bit output of std::mt19937_64 (which the standard specifies bit for bit), not by
// std::normal_distribution (whose algorithm is the library's choice): same seed, same
// numbers with any standard library.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace tipcast::rig {

/// SplitMix64 finaliser: a well-mixed 64-bit value from `x`.
constexpr std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// The seed of one sensor's stream: the node's seed mixed with a per-sensor tag.
constexpr std::uint64_t sensor_seed(std::uint64_t node_seed, std::uint64_t tag) { return mix_seed(node_seed ^ mix_seed(tag)); }

/// Standard normal numbers (Box-Muller, both values used).
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed = 0) : engine_(seed) {}
  void seed(std::uint64_t s) {
    engine_.seed(s);
    has_spare_ = false;
  }
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // u1 in (0, 1], u2 in [0, 1): 53-bit uniforms.
    const double u1 = (static_cast<double>(engine_() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * std::numbers::pi * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace tipcast::rig
