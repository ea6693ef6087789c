#!/usr/bin/env bash
# scripts/robustness-identified.sh CASES.yaml OUTDIR [--jobs N] [options]
# The identification loop of issue 19 part 3 on each rig variant of CASES.yaml: record
# pipelines/robustness/identify_drive.yaml on the variant (another seed than the evaluation's),
# `tipcast identify rig` it to OUTDIR/NAME.preset.yaml, run pipelines/robustness/predictors.yaml on
# the variant with every preset parameter set to it (one `tipcast sweep --cases`), and print the
# skill distribution (OUTDIR/sweep/distribution.csv). --help lists the options; exit 0 done, 1 a
# case failed (the others still ran), 2 bad usage. See scripts/robustness_identified.py and
# docs/results/robustness_identified.md.
set -euo pipefail
exec python3 "$(dirname "$0")/robustness_identified.py" "$@"
