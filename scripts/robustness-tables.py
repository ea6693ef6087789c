#!/usr/bin/env python3
"""Markdown tables of docs/results/robustness.md from two robustness sweeps (issue 19).

    python3 scripts/robustness-tables.py BEFORE_DIR NOW_DIR [CASES.yaml]

BEFORE_DIR and NOW_DIR are `tipcast sweep ... --cases CASES.yaml --out DIR` outputs (their
distribution.csv and summary.csv); CASES.yaml (default pipelines/robustness/evaluation.yaml)
names each case's scenario in the comment after its name. Prints the distribution per
predictor (before and now), the median skill per scenario, and the skill of every case.
"""
import csv
import os
import re
import statistics
import sys

EVALS = [("eval_modal", "`modal`"), ("eval_ekf4_mbp", "EKF type 4 model-based"),
         ("eval_ekf3_mbp", "EKF type 3 model-based"), ("eval_mbp", "model-based")]
SCENARIOS = ["step", "staircase", "backwards", "forward_back", "reversal", "halt", "push", "payload_change"]


def distribution(d):
    with open(os.path.join(d, "distribution.csv")) as f:
        return {r["eval"]: r for r in csv.DictReader(f)}


def skills(d):
    """{(case, eval): skill} of the runs that count (ok, truth RMS > 0)."""
    out = {}
    with open(os.path.join(d, "summary.csv")) as f:
        for r in csv.DictReader(f):
            if r["status"] == "ok" and r["rms_truth_m"] and float(r["rms_truth_m"]) > 0:
                out[(r["case"], r["eval"])] = float(r["rmse_m"]) / float(r["rms_truth_m"])
    return out


def percent(v):
    return "%.1f %%" % (100 * float(v)) if v else "-"


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    before, now = sys.argv[1], sys.argv[2]
    cases_file = sys.argv[3] if len(sys.argv) == 4 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "pipelines", "robustness", "evaluation.yaml")
    kind, cases = {}, []
    with open(cases_file) as f:
        for line in f:
            m = re.match(r"- name: (\S+)  # (\S+)", line)
            if m:
                kind[m.group(1)] = m.group(2)
                cases.append(m.group(1))

    db, dn = distribution(before), distribution(now)
    print("| predictor | | median skill | p90 skill | worst skill (case) | median coverage | lowest coverage |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: |")
    for e, label in EVALS:
        for tag, d in (("before", db), ("now", dn)):
            r = d[e]
            print("| %s | %s | %.3f | %.3f | %.3f (%s) | %s | %s |" % (
                label if tag == "before" else "", tag, float(r["skill_median"]), float(r["skill_p90"]),
                float(r["skill_worst"]), r["worst_run"], percent(r["coverage_95_median"]), percent(r["coverage_95_min"])))

    sb, sn = skills(before), skills(now)
    print()
    print("| scenario (cases) | " + " | ".join(label for _, label in EVALS) + " |")
    print("| --- |" + " ---: |" * len(EVALS))
    for k in SCENARIOS:
        names = [c for c in cases if kind[c] == k]
        cells = []
        for e, _ in EVALS:
            b = [sb[(c, e)] for c in names if (c, e) in sb]
            n = [sn[(c, e)] for c in names if (c, e) in sn]
            cells.append("%.2f / %.2f" % (statistics.median(b), statistics.median(n)) if b and n else "-")
        print("| %s (%d) | %s |" % (k, len(names), " | ".join(cells)))

    print()
    print("| case | scenario | " + " | ".join(label for _, label in EVALS) + " |")
    print("| --- | --- |" + " ---: |" * len(EVALS))
    for c in cases:
        cells = ["%.2f / %.2f" % (sb[(c, e)], sn[(c, e)]) if (c, e) in sb and (c, e) in sn else "-" for e, _ in EVALS]
        print("| %s | %s | %s |" % (c, kind[c], " | ".join(cells)))


if __name__ == "__main__":
    main()
