// Accelerometer calibration (thesis sections 3.1.1, 3.1.5 and 4.1.3).
//
// Conversion, eq. 3.1, per axis i:   a_i = (V_i - offset_i) / gain_i * g
// with the offset in V (the 0 g output) and the gain in V per g. Table 4.2's values are the
// defaults (x, y, z): offset 0.96885, 1.0187, 1.2715 V; gain 0.43215, 0.4383, 0.4305 V/g.
// The sign convention is the thesis's (Table 4.3): an axis facing towards gravity reads +g,
// so the z axis of a level sensor reads +9.81 m/s^2 at rest.
//
// Identification, eq. 3.7-3.8: with axis i facing towards gravity the output is `max`, facing
// against it `min`;  offset = (max + min) / 2,  gain = max - offset = (max - min) / 2.
// Eq. 3.8 prints gain = offset - max, which is minus the gain; Table 4.2's gains are the
// positive max - offset (1.401 - 0.96885 = 0.43215), which is what is used here. max and min
// are the means of every sample of the capture (section 4.1.3: "taken from the mean value").
//
// Capture file (CSV, header row, columns in any order, extra columns ignored):
//   face   which axis faces which way: x_towards, x_against, y_towards, y_against,
//          z_towards, z_against (towards = facing the direction of gravity, i.e. down)
//   x,y,z  the three output voltages, V
// Blank lines and lines starting with '#' are skipped.
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "tipcast/sdk/params.hpp"

namespace tipcast::signal {

/// One value per accelerometer axis, indexed 0 x, 1 y, 2 z.
struct AxisValues {
  double x = 0, y = 0, z = 0;
  double& operator[](int axis) { return axis == 0 ? x : axis == 1 ? y : z; }
  double operator[](int axis) const { return axis == 0 ? x : axis == 1 ? y : z; }
};

struct AccelCalibration {
  AxisValues offset = {0.96885, 1.0187, 1.2715};  ///< V at 0 g (Table 4.2)
  AxisValues gain = {0.43215, 0.4383, 0.4305};    ///< V per g (Table 4.2)
  double gravity = 9.81;                          ///< m/s^2 per g

  /// Eq. 3.1 on axis i.
  double to_accel(int axis, double volts) const { return (volts - offset[axis]) / gain[axis] * gravity; }

  /// offset_x, gain_x, offset_y, ... gravity: a new calibration may be set while running.
  static void describe(FieldList<AccelCalibration>& f) {
    constexpr double AxisValues::*axes[] = {&AxisValues::x, &AxisValues::y, &AxisValues::z};
    for (int i = 0; i < 3; ++i) {
      const std::string a(1, static_cast<char>('x' + i));
      f.field(&AccelCalibration::offset, axes[i], "offset_" + a, "zero-g output of the " + a + " axis (Table 4.2, eq. 3.7)")
          .unit("V")
          .range(-100, 100)
          .runtime();
      f.field(&AccelCalibration::gain, axes[i], "gain_" + a, "sensitivity of the " + a + " axis (Table 4.2, eq. 3.8)")
          .unit("V/g")
          .range(1e-6, 100)
          .runtime();
    }
    f.field(&AccelCalibration::gravity, "gravity", "acceleration of 1 g").unit("m/s^2").range(0.1, 100);
  }
};

/// One of the six static orientations.
struct CaptureFace {
  int axis = 0;          ///< 0 x, 1 y, 2 z
  bool towards = true;   ///< facing towards gravity (reads +g)
};

struct CaptureSample {
  CaptureFace face;
  std::array<double, 3> volts{};
};

class CalibrationDataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads a capture file; throws CalibrationDataError "FILE:LINE: reason" on bad content.
std::vector<CaptureSample> read_calibration_csv(const std::string& file);

/// "x_towards" ... "z_against".
std::string face_name(const CaptureFace& face);

struct AxisIdentification {
  bool ok = false;
  std::string error;          ///< why not, when !ok
  double max_v = 0, min_v = 0;  ///< mean output facing towards / against gravity, V
  double offset = 0, gain = 0;  ///< eq. 3.7, 3.8 (V, V/g)
  std::size_t samples_towards = 0, samples_against = 0;
};

/// Mean acceleration (eq. 3.1 with the identified calibration) of one capture: Table 4.3.
struct CaptureCheck {
  CaptureFace face;
  std::array<double, 3> accel{};  ///< m/s^2
  std::size_t samples = 0;
};

struct AccelIdentification {
  std::array<AxisIdentification, 3> axes;
  /// The calibration to use: identified axes, Table 4.2 defaults for the others.
  AccelCalibration calibration;
  std::vector<CaptureCheck> checks;  ///< in the order of Table 4.3 (z, y, x; towards first)
  bool complete() const { return axes[0].ok && axes[1].ok && axes[2].ok; }
};

AccelIdentification identify_accel(const std::vector<CaptureSample>& samples, double gravity = 9.81);

}  // namespace tipcast::signal
