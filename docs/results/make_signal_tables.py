#!/usr/bin/env python3
"""Regenerates docs/results/{filter_comparison,walking_bias,accel_speed_tests}.md (issue 5)
from the thesis pipelines. Run from the repository root after building:
    python3 docs/results/make_signal_tables.py [build/bin/tipcast]
Only the standard library; every number comes from `tipcast run --summary-json`, the
recorded delay topics and `tipcast sweep`'s summary.csv."""
import csv, json, os, statistics, subprocess, sys, tempfile

TIPCAST = sys.argv[1] if len(sys.argv) > 1 else "build/bin/tipcast"
OUT = os.path.dirname(os.path.abspath(__file__))


def run(pipeline, tmp, record=False, sets=()):
    summary = os.path.join(tmp, os.path.basename(pipeline) + ".json")
    cmd = [TIPCAST, "run", pipeline, "--summary-json", summary, "--quiet", "--no-server"]
    for s in sets:
        cmd += ["--set", s]
    if record:
        cmd += ["--record", os.path.join(tmp, "rec")]
    subprocess.run(cmd, check=True)
    with open(summary) as f:
        return json.load(f)


def last_value(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return float(rows[-1]["value"])


def filter_comparison(tmp):
    d = run("pipelines/thesis/filter_comparison.yaml", tmp, record=True)
    thesis = {"lowess": (0.086, 0.067, 0.048), "lowpass": (0.104, 0.753, 0.007),
              "savitzky_golay": (0.104, 0.822, 0.047), "moving_average": (0.077, 0.552, 0.031)}
    names = {"lowess": "Lowess", "lowpass": "Low-pass", "savitzky_golay": "Savitzky-Golay",
             "moving_average": "Moving average"}
    lines = ["# Filter comparison (thesis Table 4.1, section 4.1.2)", "",
             "Regenerate: `python3 docs/results/make_signal_tables.py` (runs",
             "`tipcast run pipelines/thesis/filter_comparison.yaml --summary-json ... --record ...`).",
             "Static: the rig's MMA7260Q x axis at rest, 6 s at 11 kHz (seed 1); sd and max |error| of",
             "the filtered signal about the true 0 m/s^2 (eval.score rmse_m / max_abs_m); time per sample",
             "is the node's mean processing time in the run (mean_ns, runtime overhead included; the",
             "library's own per-sample cost is in docs/signal.md). Lag: signal.xcorr_delay between the",
             "raw and the filtered x axis on the rig's default vibration (last 4 s window).", "",
             "| filter | sd (m/s^2) | max abs error (m/s^2) | time per sample (ns) | lag on vibration (ms) "
             "| thesis sd | thesis range | thesis time (s, MATLAB batch) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    raw = d["metrics"]["eval_static_raw"]
    lines.append("| raw (none) | %.3f | %.3f | - | - | - | 3.36 p-p | - |" % (raw["rmse_m"], raw["max_abs_m"]))
    for k in ["lowess", "lowpass", "savitzky_golay", "moving_average"]:
        m = d["metrics"]["eval_static_" + k]
        ns = d["nodes"]["static_" + k]["mean_ns"]
        lag = last_value(os.path.join(tmp, "rec", "lag_%s.delay.csv" % k)) * 1e3
        t = thesis[k]
        lines.append("| %s | %.3f | %.3f | %.0f | %.1f | %.3f | %.3f | %.3f |" %
                     (names[k], m["rmse_m"], m["max_abs_m"], ns, lag, t[0], t[1], t[2]))
    lines += ["", "Windows: 50 samples (the thesis's \"50 data points\"), centred for moving average,",
              "Savitzky-Golay (order 2) and Lowess (stamped at the window's centre, so their lag is",
              "about 0 by construction; a causal use lags by 24.5 samples = 2.2 ms); low-pass: order 2,",
              "22 Hz (D.8's design at the real 11 kHz), causal. The thesis's lags: moving average about",
              "2 ms, low-pass 1 ms (its filter was designed for 2500 Hz; a 22 Hz second-order",
              "Butterworth has a group delay of sqrt(2) / (2 pi 22 Hz) = 10.2 ms at low frequency)."]
    return "\n".join(lines) + "\n"


def walking_bias(tmp):
    d = run("pipelines/thesis/walking_bias.yaml", tmp)
    m = d["metrics"]
    lines = ["# Walking bias (thesis section 4.1.4, Figs. 4.6-4.9)", "",
             "Regenerate: `python3 docs/results/make_signal_tables.py` (runs",
             "`tipcast run pipelines/thesis/walking_bias.yaml --summary-json ...`, seed 1).",
             "The rig's accelerometer at rest for 14 s, double-integrated; largest displacement error",
             "over the run (max_abs_m; it is the error at 14 s for a drift) and its RMS.", "",
             "| case | without remover: max (m) | rms (m) | with remover: max (m) | rms (m) | improvement "
             "| thesis without | thesis with | thesis improvement |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for case, label, th in [("zero", "zero acceleration (x)", ("1.079", "0", "100 %")),
                            ("const", "constant 1 g (z, 9.81 subtracted after the remover)", ("2.7", "0.1", "90 %")),
                            ("const_g", "constant 1 g (z, 9.81 subtracted before the remover: `eval_const_g_off`)",
                             ("2.7", "0.1", "90 %"))]:
        a = m["eval_%s_raw" % case.replace("_g", "")]
        b = m["eval_const_g_off"] if case == "const_g" else m["eval_%s_removed" % case]
        imp = 100 * (1 - b["max_abs_m"] / a["max_abs_m"])
        lines.append("| %s | %.3f | %.3f | %.3f | %.3f | %.1f %% | %s | %s | %s |" %
                     (label, a["max_abs_m"], a["rmse_m"], b["max_abs_m"], b["rmse_m"], imp, *th))
    lines += kept_prose("walking_bias.md")
    return "\n".join(lines) + "\n"


def accel_speed_tests(tmp):
    out = os.path.join(tmp, "sweep")
    seeds = ",".join(str(s) for s in range(1, 26))
    subprocess.run([TIPCAST, "sweep", "pipelines/thesis/accel_speed_tests.yaml", "--grid",
                    "args.speed=0.05,0.15,0.25,0.5,1,2", "--grid", "args.seed=" + seeds, "--jobs", "2",
                    "--out", out, "--fast", "--quiet"], check=True)
    by = {}
    with open(os.path.join(out, "summary.csv")) as f:
        for r in csv.DictReader(f):
            by.setdefault(float(r["args.speed"]), []).append((float(r["rmse_m"]), float(r["max_abs_m"])))
    thesis = {0.05: "not usable (noise hides the signal)", 0.15: "1.014-2.6 m (127-325 %)",
              0.25: "0.428-1.012 m (53.5-126.5 %)", 0.5: "0.1798-0.345 m (22.5-43.1 %)",
              1.0: "0.1498-0.224 m (18.7-28 %)", 2.0: "0.13-0.24 m (16.5-30 %)"}
    lines = ["# Accelerometer displacement error against speed (thesis sections 4.1.5-4.1.6, Fig. 4.16)", "",
             "Regenerate: `python3 docs/results/make_signal_tables.py` (runs",
             "`tipcast sweep pipelines/thesis/accel_speed_tests.yaml --grid args.speed=0.05,0.15,0.25,0.5,1,2",
             "--grid args.seed=1,...,25 --jobs 2`). 0.8 m on the linear track, 25 seeds per speed; error of",
             "the double-integrated x axis (calibration, 22 Hz low-pass, the walking-bias remover) against",
             "the carriage's position, scored over the travel: from t = 0 (the carriage starts at 1 s) until",
             "it stops (`truth_after_stop: false`), as the thesis's errors are \"at the end of the 0.8 m",
             "travel\". The track moves as the KUKA's linear move: s_curve, 10 m/s^2 at most, jerk 66.7 m/s^3,",
             "so 1 m/s has no constant-acceleration phase and 2 m/s a short one (section 4.1.5). Largest",
             "error over the travel (for a drift, the error at the stop) and the RMS (Fig. 4.16's measure),",
             "mean and range over the 25 runs; in % of the 0.8 m path.", "",
             "| speed (m/s) | max error mean (m) | max error range (m) | % of 0.8 m | RMSE mean (m) | RMSE range (m) | thesis end error |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for s in sorted(by):
        mx = [v[1] for v in by[s]]
        rm = [v[0] for v in by[s]]
        lines.append("| %g | %.3f | %.3f-%.3f | %.0f %% | %.3f | %.3f-%.3f | %s |" %
                     (s, statistics.mean(mx), min(mx), max(mx), 100 * statistics.mean(mx) / 0.8,
                      statistics.mean(rm), min(rm), max(rm), thesis.get(s, "-")))
    lines += kept_prose("accel_speed_tests.md")
    return "\n".join(lines) + "\n"


def kept_prose(name):
    """The hand-written analysis after the table of docs/results/NAME (its figures come from the
    runs it names, not from this script's)."""
    with open(os.path.join(OUT, name)) as f:
        text = f.read().split("\n")
    end = max(i for i, line in enumerate(text) if line.startswith("|"))
    rest = text[end + 1:]
    return rest[:-1] if rest and rest[-1] == "" else rest


def main():
    with tempfile.TemporaryDirectory() as tmp:
        for name, make in [("filter_comparison", filter_comparison), ("walking_bias", walking_bias),
                           ("accel_speed_tests", accel_speed_tests)]:
            text = make(tmp)
            with open(os.path.join(OUT, name + ".md"), "w") as f:
                f.write(text)
            print(text)


if __name__ == "__main__":
    main()
