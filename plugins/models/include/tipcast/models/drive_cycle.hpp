// The repeating drive cycle (issue 17): the motor input that `drive: cycle` gives the
// simulated rig (rig.mflm) and that the predictors (predict.*) know in advance, defined
// once here so that both use the same one: the models family's, which both link (the
// rig for this header only).
//
// One cycle lasts kDriveCyclePeriod = 40 s and repeats from t = 0 for as long as the run
// goes. The levels are multiples of the step voltage (`voltage`, args.voltage): at the
// default 2.68 V they are the thesis's 1.34, 2.68 and 3.35 V (Table 6.1).
//
//   | from (s) | to (s) | x voltage | V at 2.68 | what                                   |
//   | -------- | ------ | --------- | --------- | -------------------------------------- |
//   |  0       |  1     |  0        |  0        | at rest                                |
//   |  1       |  7     |  1        |  2.68     | forward                                |
//   |  7       | 10     |  0        |  0        | stop                                   |
//   | 10       | 16     | -1        | -2.68     | reverse                                |
//   | 16       | 19     |  0        |  0        | stop                                   |
//   | 19       | 24     |  0.5      |  1.34     | slow forward                           |
//   | 24       | 26     |  0        |  0        | stop                                   |
//   | 26       | 31     | -0.5      | -1.34     | slow reverse                           |
//   | 31       | 33     |  0        |  0        | stop                                   |
//   | 33       | 36     |  1.25     |  3.35     | fast forward                           |
//   | 36       | 39     | -1.25     | -3.35     | reversal with no stop between          |
//   | 39       | 40     |  0        |  0        | stop                                   |
//
// Each level holds from its start (included) to its end (excluded); the volt-seconds
// forward and back are equal, so the platform ends each cycle near where it started.
#pragma once

#include <array>
#include <cmath>

namespace tipcast {

/// One level of the cycle: from `start` s into the cycle (to the next level's start), the
/// step voltage times `scale`.
struct DriveCycleLevel {
  double start;
  double scale;
};

inline constexpr double kDriveCyclePeriod = 40.0;  ///< s

inline constexpr std::array<DriveCycleLevel, 12> kDriveCycle = {{
    {0.0, 0.0},
    {1.0, 1.0},
    {7.0, 0.0},
    {10.0, -1.0},
    {16.0, 0.0},
    {19.0, 0.5},
    {24.0, 0.0},
    {26.0, -0.5},
    {31.0, 0.0},
    {33.0, 1.25},
    {36.0, -1.25},
    {39.0, 0.0},
}};

/// The cycle's motor voltage at time t (s since the start of the run) for step voltage
/// `voltage` (V); 0 before t = 0.
inline double drive_cycle_voltage(double t, double voltage) {
  if (!(t >= 0.0)) return 0.0;
  const double in_cycle = std::fmod(t, kDriveCyclePeriod);
  double scale = 0.0;
  for (const DriveCycleLevel& level : kDriveCycle) {
    if (in_cycle < level.start) break;
    scale = level.scale;
  }
  return scale * voltage;
}

}  // namespace tipcast
