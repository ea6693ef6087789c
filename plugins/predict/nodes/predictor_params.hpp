// The predictors' parameters that no library struct holds (issue 18), described once each.
// A predictor declares, besides these, the shared voltage schedule
// (tipcast/models/voltage_schedule.hpp) and its library's options: BeamHorizonParams
// (`horizon`, `grid`: predict.model_based, predict.ekf_model_based) or ModalFilterParams
// (predict.modal). Tests compare the nodes' schemas with these descriptions.
#pragma once

#include <cstdint>
#include <string>

#include "tipcast/models/beam.hpp"
#include "tipcast/predict/horizon.hpp"
#include "tipcast/predict/prediction_guard.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::predict {

/// What every predictor knows of the run besides the voltage schedule (Appendix D.16), and
/// when it says that it has predicted nothing.
struct PredictorParams {
  double payload = 0.0;     ///< kg at the tip (args.payload)
  double warn_after = 1.0;  ///< s
  /// With the `voltage` input connected, what the voltage does over the horizon: "hold" (the
  /// last measured value for ever: nothing is known in advance) or "schedule" (the voltage
  /// schedule from now on, e.g. a voltage_profile the run follows: a planned drive).
  std::string voltage_lookahead = "hold";

  static void describe(FieldList<PredictorParams>& f) {
    f.field(&PredictorParams::payload, "payload", "tip payload (args.payload)").unit("kg").range(0, 1);
    f.field(&PredictorParams::warn_after, "warn_after", "inputs arriving this long with nothing predicted: a warning saying what is missing")
        .unit("s")
        .range(1e-3, 1e6);
    f.field(&PredictorParams::voltage_lookahead, "voltage_lookahead",
            "with the voltage input connected: over the horizon hold the last measured voltage (hold), or follow the "
            "voltage schedule from now on (schedule: a planned drive, e.g. the rig's voltage_profile)")
        .choices({"hold", "schedule"});
  }

  bool follows_schedule() const { return voltage_lookahead == "schedule"; }

  /// D.12's beam with the payload, kg.
  double beam_and_payload() const { return models::kD12BeamMass + payload; }
};

/// The `preset` of the predictors that run the thesis's model ahead (predict.model_based,
/// predict.ekf_model_based): what it reads is ModelAheadParams::load_preset's
/// (predictor_support.hpp).
inline constexpr const char* kModelAheadPresetText =
    "identified preset (tipcast identify rig --out FILE): the model run ahead takes its "
    "motor, vehicle, beam and payload sections (as model.mflm), the beam's horizon its `modal:` section's frequency, "
    "damping and forcing_gain; parameters set here win; empty: the thesis's constants";

/// predict.model_based's own: how much displacement it keeps, a preset file.
struct ModelBasedParams {
  double history = 0.5;  ///< s
  std::string preset;    ///< a preset file; empty: the thesis's constants

  static void describe(FieldList<ModelBasedParams>& f) {
    f.field(&ModelBasedParams::history, "history", "displacement kept to carry a late frame to now").unit("s").range(0.01, 10);
    f.field(&ModelBasedParams::preset, "preset", kModelAheadPresetText).path();
  }
};

/// predict.ekf_model_based's own: which of the thesis's EKF predictors it is, a preset file.
struct EkfModelBasedParams {
  std::int64_t type = 4;
  std::string preset;  ///< a preset file; empty: the thesis's constants

  static void describe(FieldList<EkfModelBasedParams>& f) {
    f.field(&EkfModelBasedParams::type, "type", "EKF type: 4 adds the modelled input over the horizon, 3 does not").range(3, 4);
    f.field(&EkfModelBasedParams::preset, "preset", kModelAheadPresetText).path();
  }
};

/// predict.modal's own, besides ModalFilterParams: the horizon, the masses its priors are
/// computed from (or the identified values that replace them), how long a start or stop
/// widens the platform's uncertainty and how one is told from a measured voltage's noise,
/// how long it waits for an accelerometer before stepping without one, a preset file.
struct ModalNodeParams {
  double horizon = kDefaultHorizon;          ///< s
  double beam_mass = models::kD12BeamMass;  ///< kg, D.12's 107 g
  double tip_mass = 0.0075;                  ///< kg besides the payload (LED box, accelerometer)
  double transient = 0.3;                    ///< s
  double start_step = 0.2;                   ///< V: a measured voltage's change from its level smaller than this is noise
  double start_hold = 0.02;                  ///< s a measured voltage's change must last to be a start or stop
  double accel_timeout = 0.1;                ///< s without an accelerometer sample: the filter steps without one
  double frequency = 0.0;                    ///< rad/s, first mode; 0: D.12 for beam + payload
  double damping = 0.0;                      ///< zeta; 0: 0.0135
  double forcing_gain = 0.0;                 ///< w'' + .. = g a; 0: the cantilever's tip participation
  std::string preset;                        ///< a YAML file whose `modal:` section fills what the pipeline does not set

  static void describe(FieldList<ModalNodeParams>& f) {
    describe_horizon(f, &ModalNodeParams::horizon);
    f.field(&ModalNodeParams::beam_mass, "beam_mass", "beam mass (D.12's 107 g)").unit("kg").range(1e-3, 10);
    f.field(&ModalNodeParams::tip_mass, "tip_mass", "mass at the tip besides the payload (LED box, accelerometer)").unit("kg").range(0, 10);
    f.field(&ModalNodeParams::transient, "transient", "how long a start or stop widens the platform's uncertainty").unit("s").range(0, 10);
    f.field(&ModalNodeParams::start_step, "start_step",
            "measured voltage (the `voltage` input): a start or stop is a change of at least this from the level held "
            "since the last one (smaller ones are the measurement's noise)")
        .unit("V")
        .range(0, 48);
    f.field(&ModalNodeParams::start_hold, "start_hold",
            "measured voltage: how long a change of at least start_step must last to count as a start or stop")
        .unit("s")
        .range(0, 10);
    f.field(&ModalNodeParams::accel_timeout, "accel_timeout",
            "no accelerometer sample for this long (or none connected): the filter steps on the other inputs' clock "
            "without one (less accurate)")
        .unit("s")
        .range(1e-3, 1e3);
    f.field(&ModalNodeParams::frequency, "frequency", "first-mode frequency prior (identified); 0: D.12's for beam + payload")
        .unit("rad/s")
        .range(0, 1e3);
    f.field(&ModalNodeParams::damping, "damping", "first-mode damping ratio prior (identified); 0: 0.0135").range(0, 1);
    f.field(&ModalNodeParams::forcing_gain, "forcing_gain",
            "forcing gain prior g in w'' + 2 zeta omega w' + omega^2 w = g a (identified); 0: the cantilever's with the tip mass")
        .range(0, 10);
    f.field(&ModalNodeParams::preset, "preset",
            "identified preset (tipcast identify rig --out FILE): its `modal:` section fills the parameters this node is "
            "not given; empty: none")
        .path();
  }
};

/// The prediction guard's parameters (prediction_guard.hpp) as predict.modal declares them,
/// the guard's own defaults: on. (With a single 5 mm floor on its bound the guard clamped the
/// start the model foresees from rest, compare_predictors at 3.35 V, 70 g: skill 0.036 ->
/// 0.094; a trusted model's floor is guard_trusted_floor, 5 cm.)
struct ModalGuardParams {
  GuardParams guard;  // on, as on every predictor (issue 19)

  static void describe(FieldList<ModalGuardParams>& f) { f.fields_of(&ModalGuardParams::guard); }
};

}  // namespace tipcast::predict
