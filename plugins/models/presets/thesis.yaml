# The thesis's constants: the models' defaults (tests check this file matches them).
# Sources: Table 4.4 (motor), Appendix D.11 (load torque and masses), Table 5.3 (vehicle),
# Table 5.1 (beam). A pipeline names a preset with `preset: thesis` (or a path), and any
# constant set in the pipeline's params overrides the preset. Each section is read through
# its struct's description (tipcast/models/model_preset.hpp: motor = MotorConstants and
# LoadTorqueParams, vehicle = VehicleParams, beam = BeamParams, payload = TipPayload), so
# the keys, types and ranges are the parameters' own.
motor:
  ke: 0.482               # V s/rad, back-EMF constant
  resistance: 4.36        # ohm
  ki: 0.1297              # N m/A
  inductance: 0.0019      # H (1.9 mH)
  motor_inertia: 0.08083  # kg m^2, as Table 4.4 gives it: mechanical time constant ~5.4 s
  viscous: 0.00102        # N m s/rad
  extra_load_torque: 0.00252  # N m, the constant D.11 adds to the wheel torque
  load_accel: 0.05        # m/s^2, D.11 evaluates the wheel torque at this acceleration
vehicle:
  mass: 1.414333          # kg, platform 1.3072 + manipulator 0.107133 (D.11)
  gravity: 9.81
  mu_drive: 0.086         # driving wheel adhesion coefficient
  mu_caster: 0.03         # caster axle friction coefficient
  x_rear: 0.09            # m, centre of gravity to rear wheels
  x_front: 0.14           # m, centre of gravity to front wheel
  wheelbase: 0.23         # m
  cg_height: 0.045        # m
  wheel_radius: 0.0325    # m (65 mm wheel)
  caster_radius: 0.02     # m, as D.11 (Table 5.3: 20 mm diameter)
  axle_radius: 0.004      # m, as D.11 (Table 5.3: 4 mm diameter)
beam:
  youngs_modulus: 190.0e9 # Pa
  beam_width: 0.0288      # m
  beam_thickness: 0.00096 # m
  beam_length: 0.53       # m
  density: 7308.864       # kg/m^3 (gives the 107.1 g beam)
  beam_damping: 0.024     # N s/m
payload:
  payload: 0.0            # kg at the tip
