#!/usr/bin/env python3
"""The identification loop of issue 19 part 3 on a family of rig variants.

For each case of CASES.yaml (the cases files of pipelines/robustness/, docs/cli.md#sweep):
  1. record the identification drive (pipelines/robustness/identify_drive.yaml) on the case's rig:
     the case's overrides minus its scenario (args.voltage_profile, rig.disturbances: the drive is
     the identification's own), with args.seed = the case's + --seed-offset (another run than the
     evaluation's);
  2. `tipcast identify rig` it to OUTDIR/NAME.preset.yaml (its --json table to NAME.identify.json);
  3. run the predictors (pipelines/robustness/predictors.yaml) on the case, the case's overrides
     plus `NODE.preset=OUTDIR/NAME.preset.yaml` for every node of the pipeline whose kind takes a
     `preset` parameter, as one `tipcast sweep --cases OUTDIR/identified-cases.yaml` (with any
     --set KEY=VALUE, checked by `tipcast validate` before the drives), so the distribution
     (OUTDIR/sweep/distribution.csv, summary.md) is the sweep's own. A case's drive written the
     older way, rig.voltage_profile, is given as args.voltage_profile there, so that the
     predictors get the same profile (voltage_lookahead: schedule follows it).
It prints the distribution (median, p90, worst skill, coverage per eval node) at the end.

Exit status: 0 all done; 1 some case's drive, identification or predictor run failed (the others
still ran; a case without a preset is left out of the sweep and counted); 2 bad usage or a cases
file or pipeline that does not load.
scripts/robustness-identified.sh is the same command; docs/results/robustness_identified.md the results.
"""
from __future__ import annotations

import argparse
import concurrent.futures
import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
SCENARIO_KEYS = ("args.voltage_profile", "rig.voltage_profile", "rig.disturbances")


def log(msg: str) -> None:
    print(f"robustness-identified: {msg}", file=sys.stderr, flush=True)


def fail_usage(msg: str) -> "NoReturn":  # noqa: F821
    print(f"robustness-identified: error: {msg}", file=sys.stderr)
    sys.exit(2)


def set_value(value) -> str:
    """A --set VALUE as the sweep passes a case's: scalars as written, lists and maps as flow YAML."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, dict)):
        return yaml.safe_dump(value, default_flow_style=True).strip()
    return str(value)


def load_cases(path: Path) -> list[dict]:
    try:
        cases = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as e:
        fail_usage(f"{path}: {e}")
    if not isinstance(cases, list) or not cases:
        fail_usage(f"{path}: a cases file is a non-empty YAML list of {{name, set}}")
    names = set()
    for i, c in enumerate(cases):
        if not isinstance(c, dict) or not isinstance(c.get("name"), str) or not isinstance(c.get("set", {}), dict):
            fail_usage(f"{path}: case {i + 1}: expected {{name: NAME, set: {{KEY: VALUE}}}}")
        if c["name"] in names:
            fail_usage(f"{path}: duplicate case name '{c['name']}'")
        names.add(c["name"])
        c.setdefault("set", {})
    return cases


def preset_nodes(tipcast: str, pipeline: Path) -> list[str]:
    """The nodes of the pipeline whose kind takes a `preset` parameter (tipcast plugins --json)."""
    try:
        nodes = yaml.safe_load(pipeline.read_text())["nodes"]
    except (OSError, yaml.YAMLError, KeyError, TypeError) as e:
        fail_usage(f"{pipeline}: {e}")
    r = subprocess.run([tipcast, "plugins", "--json"], capture_output=True, text=True)
    if r.returncode != 0:
        fail_usage(f"tipcast plugins --json: {r.stderr.strip()}")
    kinds = {k["kind"]: {p["name"] for p in k["params"]} for k in json.loads(r.stdout)["kinds"]}
    return [name for name, node in nodes.items() if "preset" in kinds.get(node.get("kind"), set())]


def identify_case(tipcast: str, drive: Path, out: Path, case: dict, seed_offset: int, keep: bool,
                  duration: float | None) -> tuple[str, str | None]:
    """Records the drive and identifies the case's rig: (name, None) or (name, reason it failed)."""
    name = case["name"]
    rec = out / "recordings" / name
    preset = out / f"{name}.preset.yaml"
    run = [tipcast, "run", str(drive), "--no-server", "--fast", "--quiet", "--record", str(rec), "--overwrite"]
    if duration is not None:
        run += ["--duration", str(duration)]
    sets = {k: v for k, v in case["set"].items() if k not in SCENARIO_KEYS}
    sets["args.seed"] = int(case["set"].get("args.seed", 1)) + seed_offset
    for k, v in sets.items():
        run += ["--set", f"{k}={set_value(v)}"]
    r = subprocess.run(run, capture_output=True, text=True)
    (out / "logs" / f"{name}.drive.log").write_text(r.stderr)
    if r.returncode != 0:
        return name, f"the drive's run failed (exit {r.returncode}; logs/{name}.drive.log)"
    r = subprocess.run([tipcast, "identify", "rig", str(rec), "--json", "--quiet", "--out", str(preset)],
                       capture_output=True, text=True)
    (out / f"{name}.identify.json").write_text(r.stdout)
    (out / "logs" / f"{name}.identify.log").write_text(r.stderr)
    if not keep:
        subprocess.run(["rm", "-rf", "--", str(rec)], check=False)
    if r.returncode == 2 or not preset.exists():
        return name, f"identify rig failed (exit {r.returncode}; logs/{name}.identify.log)"
    if r.returncode == 1:  # some constant not determined: the rest is in the preset (docs/cli.md#identify-rig)
        log(f"{name}: identify rig left some constants out of the preset (exit 1; logs/{name}.identify.log)")
    return name, None


def main() -> int:
    ap = argparse.ArgumentParser(
        prog="robustness-identified",
        description="Identify each rig variant of CASES.yaml from its own drive recording, then run the "
                    "robustness predictors on it with the identified preset; prints the skill distribution.")
    ap.add_argument("cases", type=Path, help="a cases file (pipelines/robustness/evaluation.yaml)")
    ap.add_argument("outdir", type=Path, help="output directory (created; presets, logs, sweep/)")
    ap.add_argument("--jobs", type=int, default=1, help="runs at once (1 to 256, default 1)")
    ap.add_argument("--pipeline", type=Path, default=ROOT / "pipelines/robustness/predictors.yaml",
                    help="the predictors' pipeline (default pipelines/robustness/predictors.yaml)")
    ap.add_argument("--drive", type=Path, default=ROOT / "pipelines/robustness/identify_drive.yaml",
                    help="the identification drive (default pipelines/robustness/identify_drive.yaml)")
    ap.add_argument("--seed-offset", type=int, default=1000,
                    help="the drive's args.seed is the case's plus this (default 1000; not 0)")
    ap.add_argument("--drive-duration", type=float, default=None, help="simulated seconds of the drive (default the file's)")
    ap.add_argument("--duration", type=float, default=None, help="simulated seconds of each predictor run")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="an override for every predictor run, as tipcast sweep --set (repeatable; e.g. "
                         "args.voltage_lookahead=schedule: the planned drive); not for the drives")
    ap.add_argument("--tipcast", default=os.environ.get("TIPCAST", str(ROOT / "build/bin/tipcast")),
                    help="the tipcast binary (default $TIPCAST or build/bin/tipcast)")
    ap.add_argument("--keep-recordings", action="store_true", help="keep the drives' recordings (about 35 MB each)")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    a = ap.parse_args()
    for kv in a.sets:
        if "=" not in kv or kv.startswith("="):
            fail_usage(f"--set {kv}: expected KEY=VALUE")
    if not 1 <= a.jobs <= 256:
        fail_usage("--jobs must be 1 to 256")
    if a.seed_offset == 0:
        fail_usage("--seed-offset 0 would record the drive with the evaluation run's seed")
    for p in (a.cases, a.pipeline, a.drive):
        if not p.is_file():
            fail_usage(f"{p}: no such file")
    if not os.access(a.tipcast, os.X_OK):
        fail_usage(f"{a.tipcast}: not an executable (build target tipcast, or --tipcast)")
    cases = load_cases(a.cases)
    nodes = preset_nodes(a.tipcast, a.pipeline)
    if not nodes:
        fail_usage(f"{a.pipeline}: no node takes a preset parameter")
    for kv in a.sets:
        if kv.split("=", 1)[0] in {f"{n}.preset" for n in nodes}:
            fail_usage(f"--set {kv}: the presets are the identified ones")
    if a.sets:  # a typo found now, not after every drive and identification
        check = [a.tipcast, "validate", str(a.pipeline)]
        for kv in a.sets:
            check += ["--set", kv]
        r = subprocess.run(check, capture_output=True, text=True)
        if r.returncode != 0:
            fail_usage(f"--set: {r.stderr.strip() or r.stdout.strip()}")
    out = a.outdir.resolve()
    if out.exists() and any(out.iterdir()):
        fail_usage(f"{out}: exists and is not empty")
    (out / "logs").mkdir(parents=True, exist_ok=True)
    (out / "recordings").mkdir(exist_ok=True)
    log(f"{len(cases)} cases of {a.cases}; presets for {', '.join(n + '.preset' for n in nodes)}")

    start = time.monotonic()
    failures: dict[str, str] = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        futures = [pool.submit(identify_case, a.tipcast, a.drive.resolve(), out, c, a.seed_offset,
                               a.keep_recordings, a.drive_duration) for c in cases]
        for done, f in enumerate(concurrent.futures.as_completed(futures), 1):
            name, reason = f.result()
            if reason:
                failures[name] = reason
            if not a.quiet:
                log(f"identified {done}/{len(cases)} {name}: {reason or 'ok'} ({time.monotonic() - start:.0f} s)")
    if not a.keep_recordings:
        (out / "recordings").rmdir()

    identified = []
    for c in cases:
        if c["name"] in failures:
            continue
        s = dict(c["set"])
        if "rig.voltage_profile" in s and "args.voltage_profile" not in s:
            s["args.voltage_profile"] = s.pop("rig.voltage_profile")
        for n in nodes:
            s[f"{n}.preset"] = str(out / f"{c['name']}.preset.yaml")
        identified.append({"name": c["name"], "set": s})
    if not identified:
        log("no case was identified; nothing to run")
        return 1
    cases_file = out / "identified-cases.yaml"
    cases_file.write_text(f"# {a.cases} with the identified presets (scripts/robustness_identified.py)\n" +
                          yaml.safe_dump(identified, sort_keys=False, default_flow_style=None))
    sweep = [a.tipcast, "sweep", str(a.pipeline), "--cases", str(cases_file), "--jobs", str(a.jobs),
             "--out", str(out / "sweep")]
    if a.duration is not None:
        sweep += ["--duration", str(a.duration)]
    for kv in a.sets:
        sweep += ["--set", kv]
    if a.quiet:
        sweep.append("--quiet")
    log(f"predictors on {len(identified)} cases: {' '.join(sweep)}")
    r = subprocess.run(sweep)
    if r.returncode == 2:
        log("the sweep refused the identified cases (exit 2)")
        return 2
    dist = out / "sweep" / "distribution.csv"
    if dist.exists():
        with dist.open() as f:
            rows = list(csv.DictReader(f))

        def fmt(v: str, pct: bool = False) -> str:
            return "-" if v in ("", None) else (f"{100 * float(v):.1f} %" if pct else f"{float(v):.3f}")

        print(f"distribution over {len(identified)} cases with identified presets ({dist}):")
        print(f"{'eval':<16} {'runs':>4} {'median':>7} {'p90':>7} {'worst':>7} {'worst run':<16} {'cov med':>8} {'cov min':>8}")
        for row in rows:
            print(f"{row['eval']:<16} {row['runs']:>4} {fmt(row['skill_median']):>7} {fmt(row['skill_p90']):>7} "
                  f"{fmt(row['skill_worst']):>7} {row['worst_run']:<16} {fmt(row['coverage_95_median'], True):>8} "
                  f"{fmt(row['coverage_95_min'], True):>8}")
    for name, reason in failures.items():
        log(f"{name}: left out: {reason}")
    if failures:
        log(f"{len(failures)} of {len(cases)} cases not identified")
    return 1 if failures or r.returncode != 0 else 0


if __name__ == "__main__":
    sys.exit(main())
