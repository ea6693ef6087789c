// The parameters of the fusion nodes that no library struct holds (issue 18): fusion.ekf's
// own (the type, the fills, the robustness limits, the recalculation) beside TipEkfParams,
// and fusion.kf's (MultisensorKf takes matrices, not options). Node files declare them
// with spec.params; tests compare the nodes' schemas with these descriptions.
#pragma once

#include <cstdint>
#include <string>

#include "tipcast/fusion/sensor_fields.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::fusion {

/// fusion.ekf besides the filter's own options (TipEkfParams).
struct EkfNodeParams {
  std::int64_t type = 4;               ///< section 5.2.1's EKF type, 1 to 5
  double camera_noise = 1.2 / 2602.0;  ///< m: D.14's 1.2 in camera pixels at 26.02 px/cm
  double fill_noise = 1.2 / 2602.0;    ///< m
  double fill_rate = 60.0;             ///< Hz
  double base_window = 0.1;            ///< s
  AccelerometerSaturation saturation;  ///< `accel_limit`
  double outage = 0.5;                 ///< s
  double extrapolate = 0.15;           ///< s
  bool recalculation = false;          ///< section 6.4.3's windowed recalculation
  double payload = 0.0;                ///< kg, for the recalculation's beam frequency
  // With no accelerometer (issue 19): the beam's own dynamics step the filter.
  double model_noise = 0.3;            ///< m/s^2
  double beam_frequency = 0.0;         ///< rad/s; 0: D.12's for the beam and `payload`
  double beam_damping = 0.0;           ///< zeta; 0: D.12's 0.0135
  double accel_bias = 0.0;             ///< m/s^2, taken off the accelerometer's x (identified)
  std::string preset;                  ///< a YAML file whose `fusion:` section fills what the pipeline does not set

  static void describe(FieldList<EkfNodeParams>& f) {
    f.field(&EkfNodeParams::type, "type", "EKF type of section 5.2.1: what stands in for missing camera data").range(1, 5).runtime();
    f.field(&EkfNodeParams::camera_noise, "camera_noise", "sd of a camera deflection (D.14's 1.2, in camera pixels at 26.02 px/cm)")
        .unit("m")
        .range(1e-7, 1)
        .runtime();
    f.field(&EkfNodeParams::fill_noise, "fill_noise", "sd of one fill, the stand-in for a camera frame (as camera_noise)")
        .unit("m")
        .range(1e-7, 1)
        .runtime();
    f.field(&EkfNodeParams::fill_rate, "fill_rate", "fills per second (the camera's frame rate)").unit("Hz").range(0.1, 1e5);
    f.field(&EkfNodeParams::base_window, "base_window", "window of the platform-acceleration fit on the velocity").unit("s").range(0.002, 5);
    f.fields_of(&EkfNodeParams::saturation);
    f.field(&EkfNodeParams::outage, "outage", "camera silence reported as an outage").unit("s").range(0.01, 1e3);
    f.field(&EkfNodeParams::extrapolate, "extrapolate",
            "types 2 and 3: how far past the newest frame the camera is extrapolated (D.14: without limit)")
        .unit("s")
        .range(0.001, 10);
    f.field(&EkfNodeParams::recalculation, "recalculation",
            "correct the modelled vibration once per cycle by a fit to the last cycle's camera frames (section 6.4.3)");
    f.field(&EkfNodeParams::payload, "payload", "tip payload, for the beam frequency of the recalculation").unit("kg").range(0, 1);
    f.field(&EkfNodeParams::model_noise, "model_noise",
            "with no accelerometer: sd of the beam model's relative acceleration (the process noise of its steps)")
        .unit("m/s^2")
        .range(1e-6, 1e3);
    f.field(&EkfNodeParams::beam_frequency, "beam_frequency",
            "with no accelerometer: the beam's first-mode frequency in its model (0: D.12's for the beam and payload)")
        .unit("rad/s")
        .range(0, 1e3);
    f.field(&EkfNodeParams::beam_damping, "beam_damping", "with no accelerometer: the beam's damping ratio in its model (0: D.12's 0.0135)")
        .range(0, 1);
    f.field(&EkfNodeParams::accel_bias, "accel_bias", "accelerometer bias on x, taken off each reading (identified; 0: none)")
        .unit("m/s^2")
        .range(-100, 100);
    f.field(&EkfNodeParams::preset, "preset",
            "identified preset (tipcast identify rig --out FILE): its `fusion:` section fills the parameters this node is "
            "not given; empty: none")
        .path();
  }
};

/// fusion.kf: the input's and the three measurements' noise, the initial variance.
struct KfNodeParams {
  double process_noise = 1.2;      ///< m/s^2, sd of the input
  double r1 = 1.2e-3, r2 = 1.2e-3, r3 = 1.2e-3;  ///< m, sd of z1, z2, z3
  double initial_variance = 1e-4;  ///< m^2 on w and w'

  /// The sd of measurement i (0: z1).
  double r(int i) const { return i == 0 ? r1 : i == 1 ? r2 : r3; }

  static void describe(FieldList<KfNodeParams>& f) {
    f.field(&KfNodeParams::process_noise, "process_noise", "sd s of the input (Q)").unit("m/s^2").range(1e-9, 1e6);
    f.field(&KfNodeParams::r1, "r1", "sd of z1").unit("m").range(1e-9, 1e3);
    f.field(&KfNodeParams::r2, "r2", "sd of z2").unit("m").range(1e-9, 1e3);
    f.field(&KfNodeParams::r3, "r3", "sd of z3").unit("m").range(1e-9, 1e3);
    f.field(&KfNodeParams::initial_variance, "initial_variance", "initial variance of w and w'").unit("m^2").range(1e-12, 1);
  }
};

}  // namespace tipcast::fusion
