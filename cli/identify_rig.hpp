// tipcast identify rig REC [--out PRESET.yaml]: the rig's constants from a recording
// (docs/cli.md#identify); the fitting is models/rig_identification.hpp's.
#pragma once

#include <string>

namespace tipcast::cli {

struct IdentifyRigArgs {
  std::string dir;                   ///< the recording
  std::string out;                   ///< preset YAML to write (empty: none)
  std::string camera = "rig/camera";     ///< image topic: frames tracked, t_avail - t the delay
  std::string deflection;                ///< scalar topic of deflections to use instead of tracking
  std::string encoder = "rig/encoder";   ///< count topic
  std::string voltage = "rig/voltage";   ///< scalar topic
  std::string accel = "rig/accel";       ///< vector3 topic, raw volts (Table 4.2 calibration)
  double counts_per_rev = 2248.8;
  double wheel_radius = 0.0325;  ///< m
  double px_per_m = 2602.0;
  double x_rest = 215.0;         ///< px (the fitted offset absorbs an error in it)
  bool json = false;
  bool quiet = false;
};

int identify_rig_command(const IdentifyRigArgs& args);
/// What is fitted and how, shown after `tipcast identify rig --help`.
std::string identify_rig_help();

}  // namespace tipcast::cli
