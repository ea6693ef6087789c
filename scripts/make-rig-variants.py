#!/usr/bin/env python3
"""Writes the robustness family of rig variants (issue 19): two `tipcast sweep --cases` files.

    python3 scripts/make-rig-variants.py            # writes pipelines/robustness/{tuning,evaluation}.yaml
    python3 scripts/make-rig-variants.py --out DIR  # elsewhere

Each case is one variant of the simulated rig (node `rig`, kind rig.mflm, of
pipelines/robustness/predictors.yaml) drawn from the family below with random.Random(seed),
so the files are the same on every machine. The tuning set (seed 1019, 12 cases) is what
defaults may be tuned on; the evaluation set (seed 2019, 36 cases) is only measured.

The family (today's rig, docs/conventions.md, is the centre):
  platform_mass              x 0.7 .. 1.3
  torque_constant, emf_constant   x 0.85 .. 1.15 each
  backlash                   0 .. 2 x today's 0.026 rad
  rolling_static/_coulomb    x 0.5 .. 1.5 (one factor, so breakaway stays above sliding)
  rolling_viscous            x 0.5 .. 1.5
  cable_drag                 0 .. 2 x today's 0.4 N/m
  torque_ripple              0 .. 0.15, torque_ripple_per_rev one of 2, 4, 6, 12
  first_mode_frequency       1.5 .. 4 Hz (log-uniform; with the starting payload)
  damping_ratio              0.005 .. 0.05 (log-uniform)
  payload                    0 .. 0.1 kg (the predictors are told it: args.payload)
  camera_lag_mean            0.06 .. 0.15 s; camera_fps_max 30 .. 60 Hz, fps_min 95 % of it
  accel_noise_pp, accel_bias_std  x 1 .. 2 of the thesis's
Scenarios (args.voltage_profile, which drives the rig, and rig.disturbances): the predictors
get the measured voltage, so none is known to them in advance unless a sweep tells them the
profile with args.voltage_lookahead=schedule (the planned drive, as D.16 knows its step); a
disturbance is never told. The scenarios: a step, a staircase, driving backwards, forward then
backwards, a reversal with no stop, a halt while driving, a push at rest, a payload change
mid-run (not told to the predictors). Voltages 1 to 3.5 V either way, as in the thesis.
"""
import argparse
import math
import os
import random

TUNING_SEED = 1019
EVALUATION_SEED = 2019
TUNING_CASES = 12
EVALUATION_CASES = 36

# Today's rig (rig.mflm defaults).
PLATFORM_MASS = 1.3072
TORQUE_CONSTANT = 0.1297
EMF_CONSTANT = 0.482
BACKLASH = 0.026
ROLLING_STATIC = 0.04346
ROLLING_COULOMB = 0.0251
ROLLING_VISCOUS = 0.0022
CABLE_DRAG = 0.4
ACCEL_NOISE_PP = 3.36
ACCEL_BIAS_STD = 0.05

SCENARIOS = ["step", "staircase", "backwards", "forward_back", "reversal", "halt", "push", "payload_change"]


def r4(x):
    """Four significant digits, as text YAML and --set read back exactly."""
    if x == 0:
        return "0"
    return "%.4g" % x


def log_uniform(rng, lo, hi):
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def flow_list(values):
    return "[" + ", ".join(values) + "]"


def scenario(rng, kind, payload):
    """(voltage_profile, disturbances) for one scenario; times in s, voltages in V."""
    v = rng.uniform(1.0, 3.5)
    start = rng.uniform(0.8, 1.5)
    length = rng.uniform(5.0, 10.0)
    disturbances = []
    if kind == "step":
        profile = [start, v, start + length, 0]
    elif kind == "staircase":
        levels = sorted(rng.uniform(1.0, 3.5) for _ in range(4))
        if rng.random() < 0.5:
            levels.reverse()
        profile = []
        t = start
        for level in levels:
            profile += [t, level]
            t += rng.uniform(2.5, 4.0)
        profile += [t, 0]
    elif kind == "backwards":
        profile = [start, -v, start + length, 0]
    elif kind == "forward_back":
        t1 = start + rng.uniform(4.0, 6.0)
        t2 = t1 + rng.uniform(1.5, 3.0)
        t3 = t2 + rng.uniform(4.0, 6.0)
        profile = [start, v, t1, 0, t2, -rng.uniform(1.0, 3.5), t3, 0]
    elif kind == "reversal":
        t1 = start + rng.uniform(4.0, 6.0)
        t2 = t1 + rng.uniform(4.0, 6.0)
        profile = [start, v, t1, -rng.uniform(1.0, 3.5), t2, 0]
    elif kind == "halt":
        profile = [start, v, start + length + 3, 0]
        t = start + rng.uniform(2.5, 4.0)
        disturbances.append("{kind: halt, t: %s, duration: %s}" % (r4(t), r4(rng.uniform(1.0, 3.0))))
    elif kind == "push":
        profile = [start, v, start + length, 0]
        t = start + length + rng.uniform(3.0, 6.0)
        disturbances.append("{kind: push, t: %s, impulse: %s, duration: 0.02}" % (r4(t), r4(rng.uniform(0.1, 0.3))))
    elif kind == "payload_change":
        profile = [start, v, start + length, 0]
        t = start + length + rng.uniform(1.0, 4.0)
        new = payload
        while abs(new - payload) < 0.02:
            new = rng.uniform(0.0, 0.1)
        disturbances.append("{kind: payload, t: %s, payload: %s}" % (r4(t), r4(new)))
    else:
        raise ValueError(kind)
    return flow_list([r4(x) for x in profile]), flow_list(disturbances)


def variant(rng, name, seed, kind):
    rolling = rng.uniform(0.5, 1.5)
    payload = rng.uniform(0.0, 0.1)
    fps_max = rng.uniform(30.0, 60.0)
    noise = rng.uniform(1.0, 2.0)
    profile, disturbances = scenario(rng, kind, payload)
    sets = [
        ("rig.platform_mass", r4(PLATFORM_MASS * rng.uniform(0.7, 1.3))),
        ("rig.torque_constant", r4(TORQUE_CONSTANT * rng.uniform(0.85, 1.15))),
        ("rig.emf_constant", r4(EMF_CONSTANT * rng.uniform(0.85, 1.15))),
        ("rig.backlash", r4(BACKLASH * rng.uniform(0.0, 2.0))),
        ("rig.rolling_static", r4(ROLLING_STATIC * rolling)),
        ("rig.rolling_coulomb", r4(ROLLING_COULOMB * rolling)),
        ("rig.rolling_viscous", r4(ROLLING_VISCOUS * rng.uniform(0.5, 1.5))),
        ("rig.cable_drag", r4(CABLE_DRAG * rng.uniform(0.0, 2.0))),
        ("rig.torque_ripple", r4(rng.uniform(0.0, 0.15))),
        ("rig.torque_ripple_per_rev", str(rng.choice([2, 4, 6, 12]))),
        ("rig.first_mode_frequency", r4(log_uniform(rng, 1.5, 4.0))),
        ("rig.damping_ratio", r4(log_uniform(rng, 0.005, 0.05))),
        ("rig.payload", r4(payload)),
        ("rig.camera_lag_mean", r4(rng.uniform(0.06, 0.15))),
        ("rig.camera_fps_min", r4(0.95 * fps_max)),
        ("rig.camera_fps_max", r4(fps_max)),
        ("rig.accel_noise_pp", flow_list([r4(ACCEL_NOISE_PP * noise)] * 3)),
        ("rig.accel_bias_std", r4(ACCEL_BIAS_STD * rng.uniform(1.0, 2.0))),
        ("args.voltage_profile", profile),  # the rig drives it; a predictor knows it only when told (voltage_lookahead)
        ("rig.disturbances", disturbances),
        ("args.payload", r4(payload)),  # the nominal payload the predictors are told (not a mid-run change)
        ("args.seed", str(seed)),
    ]
    lines = ["- name: %s  # %s" % (name, kind), "  set:"]
    lines += ["    %s: %s" % (k, v) for k, v in sets]
    return "\n".join(lines) + "\n"


def cases_file(role, seed, count, prefix, first_run_seed):
    rng = random.Random(seed)
    kinds = (SCENARIOS * (count // len(SCENARIOS) + 1))[:count]
    rng.shuffle(kinds)
    head = [
        "# %s set of the robustness family (issue 19): %d rig variants for" % (role, count),
        "#   tipcast sweep pipelines/robustness/predictors.yaml --cases pipelines/robustness/%s.yaml --jobs 2 --out DIR" % prefix,
        "# Generated by `python3 scripts/make-rig-variants.py` (random.Random(%d)); do not edit by hand." % seed,
    ]
    if role == "evaluation":
        head.append("# No default may be tuned on this set: it is only measured (docs/results/robustness.md).")
    else:
        head.append("# Defaults may be tuned on this set; the evaluation set is kept apart.")
    body = [variant(rng, "%s-%02d" % (prefix, i + 1), first_run_seed + i, kinds[i]) for i in range(count)]
    return "\n".join(head) + "\n" + "".join(body)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(here, "..", "pipelines", "robustness"), help="output directory")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for role, seed, count, prefix, run_seed in [
        ("tuning", TUNING_SEED, TUNING_CASES, "tuning", 101),
        ("evaluation", EVALUATION_SEED, EVALUATION_CASES, "evaluation", 201),
    ]:
        path = os.path.join(args.out, prefix + ".yaml")
        with open(path, "w") as f:
            f.write(cases_file(role, seed, count, prefix, run_seed))
        print("wrote %s (%d cases)" % (os.path.normpath(path), count))


if __name__ == "__main__":
    main()
