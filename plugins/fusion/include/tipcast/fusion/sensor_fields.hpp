// Parameters the fusion filters and predict.modal share, described once (issue 18): both
// take the same accelerometer and camera, so they name, bound and explain these the same.
//
//   AccelerometerSaturation  `accel_limit`: the reading beyond which the accelerometer is
//                            saturated (fusion.ekf replaces such a sample, predict.modal
//                            leaves it out of its step's mean)
//   CameraFrameHistory       `history`: how late a camera frame may arrive and still be
//                            applied at its capture time (TipEkf, ModalFilter)
//
// Each is a member of the structs that use it (TipEkfParams::frames,
// ModalFilterParams::saturation and ::frames, fusion.ekf's node parameters) and enters
// their descriptions through FieldList::fields_of.
#pragma once

#include "tipcast/sdk/params.hpp"

namespace tipcast::fusion {

/// The MMA7260Q at its 1.5 g range saturates at 14.7 m/s^2.
struct AccelerometerSaturation {
  double accel_limit = 14.7;  ///< m/s^2

  static void describe(FieldList<AccelerometerSaturation>& f) {
    f.field(&AccelerometerSaturation::accel_limit, "accel_limit", "accelerometer reading taken as saturated (MMA7260Q: 1.5 g)")
        .unit("m/s^2")
        .range(0.1, 1e4);
  }
};

/// How long a filter keeps its steps for camera frames that arrive late (the camera's
/// lag is about 0.1 s, section 6.3.3).
struct CameraFrameHistory {
  double history = 0.5;  ///< s

  static void describe(FieldList<CameraFrameHistory>& f) {
    f.field(&CameraFrameHistory::history, "history", "how late a camera frame may arrive and still be applied")
        .unit("s")
        .range(0.001, 10);
  }
};

}  // namespace tipcast::fusion
