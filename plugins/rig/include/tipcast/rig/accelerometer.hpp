// The tip accelerometer: a Freescale MMA7260Q (+-1.5 g range) read by an NI 9201 at
// 11 kHz, as characterised in thesis sections 3.1 and 4.1. Output: the three raw axis
// voltages. Axes: x along the vibration (positive forward, the direction of travel),
// y lateral, z facing gravity (the thesis's convention: z reads +1 g at rest, Table 4.3).
//
// Per sample k (fixed dt = 1 / rate; the filter advances once per sample, the bias once per
// kBiasSubsteps samples with the matching pole: it drifts over tenths of a second, so
// updating it at 1 kHz instead of 11 kHz changes nothing measurable and halves the draws):
//   a       specific force at the tip, m/s^2 (tip_specific_force: platform plus beam
//           acceleration on x, gravity on z)
//   s_i     = (a_i + sum_j c_ij a_j) / g          cross-axis coupling (c up to 5 %, datasheet)
//   f_i     = p_i f_i + (1 - p_i) s_i             single-pole low-pass (the part's internal
//           switched-capacitor filter: 350 Hz on x and y, 150 Hz on z); p_i = exp(-2 pi f_c dt)
//           is the exact discretisation for an input held over the sample period; the first
//           sample starts the filter settled
//   b_i     = r b_i + sigma_b sqrt(1 - r^2) N(0,1)  walking bias, m/s^2: an Ornstein-Uhlenbeck
//           process (bounded random walk), r = exp(-11 dt / tau_b) per update, started from its stationary
//           distribution (section 4.1.4: it drifts between about -0.14 and +0.17 m/s^2 over 14 s)
//   n_i     = sigma_n,i N(0,1)                     white noise at the sampling rate, m/s^2: the
//           thesis's 3.36 m/s^2 peak to peak at rest (section 4.1.1) is mostly acquisition noise,
//           far above the part's own (about 0.35 m/s^2 p-p), so it is added after the filter.
//           sigma_n is set so that the expected peak to peak (range) of noise_window seconds of
//           samples is noise_pp
//   V_i     = offset_i + gain_i (f_i + (b_i + n_i) / g)   Table 4.2 offsets and gains
//   V_i     clipped to [0, supply] (the output cannot leave its rails)
//   V_i     quantised by the ADC: round(V / lsb) lsb, lsb = 2 adc_range / 2^adc_bits
//           (20 V / 4096 = 4.88 mV: about 0.11 m/s^2 per step at these gains), codes clamped to
//           the converter's range.
// Not modelled: the tilt of the sensor with the beam's slope (gravity leaking into x),
// temperature drift, the part's 1 ms start-up.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "tipcast/rig/mflm_rig.hpp"
#include "tipcast/rig/sensor_random.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::rig {

/// The accelerometer's options; described under the `accel_*` names of the rig nodes.
/// The per-axis lists hold 3 values (x, y, z), the cross-axis one 6 (validate()).
struct AccelerometerParams {
  double rate = 11000.0;                                   ///< Hz (section 3.1.3: 11 kHz)
  std::vector<double> offset = {0.96885, 1.0187, 1.2715};  ///< V at 0 g (Table 4.2)
  std::vector<double> gain = {0.43215, 0.4383, 0.4305};    ///< V per g (Table 4.2)
  /// Cross-axis sensitivities c_xy, c_xz, c_yx, c_yz, c_zx, c_zy (c_ij: axis i's response to
  /// axis j). Defaults: Table 4.3's readings of the other axes when one axis faces gravity,
  /// divided by g (0.45 % to 3.1 %, within the datasheet's 5 %).
  std::vector<double> cross_axis = {0.0155, 0.0045, 0.0309, 0.0217, 0.0065, 0.0214};
  std::vector<double> bandwidth = {350.0, 350.0, 150.0};  ///< Hz, -3 dB of the single-pole filter
  std::vector<double> noise_pp = {3.36, 3.36, 3.36};      ///< m/s^2, expected p-p at rest (4.1.1)
  double noise_window = 1.0;                              ///< s over which noise_pp is the expected range
  double bias_std = 0.05;                                 ///< m/s^2, stationary std of the walking bias
  double bias_tau = 0.4;                                  ///< s, correlation time of the walking bias
  double supply = 3.3;                                    ///< V, output clips to [0, supply]
  double adc_range = 10.0;                                ///< V, converter input +-adc_range
  int adc_bits = 12;
  /// m/s^2 per g; not described: the rig node sets its own `gravity` here.
  double gravity = 9.81;

  static void describe(FieldList<AccelerometerParams>& f);
  /// The lists' lengths: 3 per-axis values, 6 cross-axis sensitivities.
  std::optional<FieldProblem> validate() const;
};

/// Expected range (max - min) of n independent standard normal numbers.
double expected_normal_range(std::int64_t n);

/// The specific force the tip accelerometer feels, m/s^2 in its axes. In the world frame it
/// is (a, 0, g) with a = base_a - tip_w_ddot the tip's absolute acceleration along the travel
/// (w is the lag); the sensor turns with the beam's slope at the tip (tip_tilt, leaning
/// forward > 0), so x reads a cos(tilt) - g sin(tilt) and z a sin(tilt) + g cos(tilt): at
/// 1 cm of deflection the tilt is about 0.03 rad and gravity adds about 0.3 m/s^2 to x, an
/// error the thesis's processing (which assumes x horizontal) does not model.
std::array<double, 3> tip_specific_force(const RigTruth& s, double gravity);

class Accelerometer {
 public:
  Accelerometer(const AccelerometerParams& p, std::uint64_t seed);

  /// Next sample (the three voltages) for the specific force `a` (m/s^2) at its time.
  std::array<double, 3> sample(const std::array<double, 3>& a);

  const AccelerometerParams& params() const { return p_; }
  double lsb() const { return lsb_; }
  double noise_sigma(int axis) const { return sigma_n_[axis]; }
  /// Walking bias of each axis after the last sample, m/s^2.
  const std::array<double, 3>& bias() const { return bias_; }

 private:
  AccelerometerParams p_;
  Gaussian noise_, walk_;
  std::array<double, 3> pole_{}, sigma_n_{}, filtered_{}, bias_{};
  double bias_pole_ = 0.0, bias_kick_ = 0.0, lsb_ = 0.0, code_min_ = 0.0, code_max_ = 0.0;
  static constexpr int kBiasSubsteps = 11;
  int bias_phase_ = 0;
  bool started_ = false;
};

}  // namespace tipcast::rig
