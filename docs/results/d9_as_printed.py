#!/usr/bin/env python3
"""D.9's `sortout` exactly as the thesis prints it (in place; ff and kk fixed at the first quiet
window of a run, so only that window's interior is zeroed), applied offline to the rig's
low-passed accelerometer signal recorded by the thesis pipelines, double-integrated
(trapezoidal) and scored; beside it the same record without a remover and with signal.walking_bias
(what the text means, tipcast/signal/walking_bias.hpp). Cited by accel_speed_tests.md and
walking_bias.md. Only the standard library. Run from the repository root after building:
    python3 docs/results/d9_as_printed.py [build/bin/tipcast] [seeds (default 10)]"""
import csv, math, os, statistics, subprocess, sys, tempfile

TIPCAST = sys.argv[1] if len(sys.argv) > 1 else "build/bin/tipcast"
SEEDS = range(1, 1 + (int(sys.argv[2]) if len(sys.argv) > 2 else 10))


def sortout(x, window=500, step=25, threshold=0.045):
    """D.9 line by line (MATLAB's 1-based x(j:k) is x[j - 1:k])."""
    x = list(x)
    n1, k, ff, kk = len(x), window, 0, 0
    for j in range(1, n1 + 1, step):
        k = min(k, n1)
        w = x[j - 1:k]
        mn = sum(w) / len(w)
        sd = math.sqrt(sum((v - mn) ** 2 for v in w) / (len(w) - 1)) if len(w) > 1 else 0.0
        if sd < threshold:
            if ff == 0:
                ff, kk = j + 25, k - 25
            if -1 < mn < 1:
                x[ff - 1:kk] = [0.0] * max(0, kk - ff + 1)
            else:
                x[j - 1:k] = [mn] * (k - j + 1)
        else:
            ff = 0
        k += step
    return x


def record(pipeline, tmp, sets, duration=None):
    out = os.path.join(tmp, "rec")
    subprocess.run(["rm", "-rf", out], check=True)
    cmd = [TIPCAST, "run", pipeline, "--no-server", "--quiet", "--fast", "--record", out]
    for s in sets:
        cmd += ["--set", s]
    if duration:
        cmd += ["--duration", "%.4f" % duration]
    subprocess.run(cmd, check=True, capture_output=True)
    return out


def columns(path, names):
    rows = list(csv.reader(open(path)))
    head = rows[0]
    return [[float(r[0]) for r in rows[1:]]] + [[float(r[head.index(n)]) for r in rows[1:]] for n in names]


def positions(t, a):
    """Trapezoidal double integral of a from rest at t[0]."""
    vel = pos = 0.0
    out = [0.0]
    for k in range(1, len(t)):
        h = t[k] - t[k - 1]
        v1 = vel + 0.5 * h * (a[k - 1] + a[k])
        pos += 0.5 * h * (vel + v1)
        vel = v1
        out.append(pos)
    return out


def speed_tests():
    """accel_speed_tests.yaml as in the thesis's first version (trapezoid, 5 m/s^2) over the travel."""
    pipeline = "pipelines/thesis/accel_speed_tests.yaml"
    print("Displacement error over the travel (max |error| mean and range over seeds %d-%d, m):" % (SEEDS[0], SEEDS[-1]))
    with tempfile.TemporaryDirectory() as tmp:
        for speed in [0.05, 0.15, 0.25, 0.5, 1, 2]:
            res = {"none": [], "walking_bias": [], "D.9 as printed": []}
            stop = 1 + 0.8 / speed + speed / 5
            for seed in SEEDS:
                rec = record(pipeline, tmp, ["args.speed=%g" % speed, "args.seed=%d" % seed, "args.profile=trapezoid",
                                             "args.acceleration=5"], stop + 0.2)
                t, lp = columns(os.path.join(rec, "lp.out.csv"), ["x"])
                tw, wb = columns(os.path.join(rec, "wb.out.csv"), ["x"])
                tt, d = columns(os.path.join(rec, "track.truth.csv"), ["base_d"])
                truth = dict(zip((round(x, 6) for x in tt), d))
                def score(ts, a):
                    p = positions(ts, a)
                    return max(abs(p[k] - truth[round(ts[k], 6)]) for k in range(0, len(ts), 11)
                               if ts[k] <= stop and round(ts[k], 6) in truth)
                res["none"].append(score(t, lp))
                res["walking_bias"].append(score(tw, wb))
                res["D.9 as printed"].append(score(t, sortout(lp)))
            print("  %g m/s: " % speed + "; ".join("%s %.3f (%.3f-%.3f)" % (k, statistics.mean(v), min(v), max(v))
                                                  for k, v in res.items()), flush=True)


def walking_bias():
    pipeline = "pipelines/thesis/walking_bias.yaml"
    print("Walking bias, 14 s at rest: largest displacement error (m) and improvement:")
    with tempfile.TemporaryDirectory() as tmp:
        for seed in list(SEEDS)[:3]:
            # A copy without the pipeline's `record:` list records every topic (lp/out among them).
            copy = os.path.join(tmp, "walking_bias_all_topics.yaml")
            with open(pipeline) as f, open(copy, "w") as g:
                g.writelines(line for line in f if not line.startswith("record:"))
            rec = record(copy, tmp, ["args.seed=%d" % seed])
            t, x, z = columns(os.path.join(rec, "lp.out.csv"), ["x", "z"])
            worst = lambda a: max(abs(p) for p in positions(t, a))
            zero_raw, zero_d9 = worst(x), worst(sortout(x))
            g = [v - 9.81 for v in z]
            g_raw, g_d9, g_d9_off = worst(g), worst([v - 9.81 for v in sortout(z)]), worst(sortout(g))
            print("  seed %d: zero %.3f, D.9 as printed %.3f (%.0f %%); 1 g %.3f, D.9 as printed %.3f (%.0f %%), "
                  "on z - 9.81 %.3f (%.0f %%)" % (seed, zero_raw, zero_d9, 100 * (1 - zero_d9 / zero_raw), g_raw, g_d9,
                                                   100 * (1 - g_d9 / g_raw), g_d9_off, 100 * (1 - g_d9_off / g_raw)), flush=True)


if __name__ == "__main__":
    walking_bias()
    speed_tests()
