#!/usr/bin/env bash
# The main job: install what is missing, build, run the thesis scenario with every component its
# own process (lockstep over Cyclone DDS on loopback), and leave the recording, measures and plots
# in runs/thesis/ (or OUT). Usage: scripts/demo.sh [--controller KIND] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
CONTROLLER=empi
OUT=runs/thesis
while (($#)); do
  case "$1" in
    --controller) CONTROLLER=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    -h|--help) sed -n '2,5p' "$0"; exit 0 ;;
    *) echo "demo: unknown option $1" >&2; exit 2 ;;
  esac
done
# The run needs only the foresight program; scripts/test.sh builds everything.
BUILD_TARGETS=foresight bash scripts/setup.sh
./build/bin/foresight run --scenario thesis --controller "$CONTROLLER" --estimators --out "$OUT"
if ./build/bin/foresight --help | grep -q '^  plot '; then
  ./build/bin/foresight plot "$OUT/run.mcap" --out "$OUT/plots"
fi
echo "demo: measures in $OUT/measures.json"
