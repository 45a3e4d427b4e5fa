#!/bin/bash
# Regenerates the golden recordings of tests/golden/ (see README.md there).
# usage: bash tests/golden/regenerate.sh [path/to/foresight]
set -euo pipefail
bin=${1:-build/bin/foresight}
here=$(cd "$(dirname "$0")" && pwd)
for controller in stiffness empi; do
  tmp=$(mktemp -d)
  # stiffness reads the raw force; empi the force estimator's (it refuses the raw, biased force).
  est=--estimators
  [[ $controller == stiffness ]] && est=--no-estimators
  "$bin" run --scenario thesis --controller "$controller" $est --quiet --domain "${FORESIGHT_DOMAIN:-37}" --out "$tmp" > "$tmp/run.log" 2>&1 \
    || { cat "$tmp/run.log"; exit 1; }
  # The first 4 s hold free motion, the impact and the force hold; inputs and commands only.
  "$bin" recover "$tmp/run.mcap" --out "$here/$controller.mcap" --until 4 --zstd-level 19 \
    --topics joint_state,reference,raw_wrench,filtered_wrench,joint_torque_command
  rm -rf "$tmp"
done
ls -l "$here"/*.mcap
