#!/usr/bin/env bash
# Regenerates the shipped lower-level policies in assets/policies/ with this project's own trainer.
# Usage: scripts/train-pretrained.sh [name ...]   (default: all). Runs are sequential; each uses both cores.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-target}/release/chemoswim
out=${RUNS:-runs}
mkdir -p "$out" assets/policies
train() { # name robot hinges skill iterations seed
  local name=$1
  "$bin" train low --robot "$2" --hinges "$3" --skill "$4" --iterations "$5" --seed "$6" \
    --out "$out/$name" --checkpoint-every 50 --resume 2>/dev/null \
  || "$bin" train low --robot "$2" --hinges "$3" --skill "$4" --iterations "$5" --seed "$6" \
    --out "$out/$name" --checkpoint-every 50
  cp "$out/$name/policy.json" "assets/policies/$name.json"
  cp "$out/$name/provenance.json" "assets/policies/$name.provenance.json"
  cp "$out/$name/curve.csv" "assets/policies/$name.curve.csv"
  cp "$out/$name/curve.svg" "assets/policies/$name.curve.svg"
}
ALL=("$@")
want() { [ ${#ALL[@]} -eq 0 ] && return 0; for w in "${ALL[@]}"; do [ "$w" = "$1" ] && return 0; done; return 1; }
want flagellar9-propel && train flagellar9-propel flagellar 9 propel 800 1
want flagellar9-reorient && train flagellar9-reorient flagellar 9 reorient 800 1
want flagellar4-propel && train flagellar4-propel flagellar 4 propel 300 1
want flagellar4-reorient && train flagellar4-reorient flagellar 4 reorient 300 1
want ameboid20-propel && train ameboid20-propel ameboid 20 propel 1200 1
exit 0
