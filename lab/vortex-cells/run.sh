#!/usr/bin/env bash
# The chain's Fig. 5C sweep (success against U_v/U, 30 trials per ratio, t = 1000) in vortex cells
# larger than the paper's L, with the shipped policies: writes one JSON per case and README-table.md
# to lab/vortex-cells/ (or $OUT). Usage: lab/vortex-cells/run.sh [cell ...] (default 2 3).
# U = 0.0468 is the chain's forward speed (Fig. 2 row of `chemoswim repro`).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-target}/release/chemoswim
out=${OUT:-lab/vortex-cells}
mkdir -p "$out"
cells=("$@"); [ ${#cells[@]} -eq 0 ] && cells=(2 3)
ratios=(0.5 1 2 3 4 5 6 8 10)
for c in "${cells[@]}"; do
  for r in "${ratios[@]}"; do
    uv=$(awk -v r="$r" 'BEGIN { printf "%.6f", r * 0.0468 }')
    "$bin" eval high --robot flagellar --hinges 9 --scenario vortex --value "$uv" --cell "$c" \
      --trials 30 --json > "$out/chain-cell$c-ratio$r.json" 2> /dev/null
    echo "cell $c L, U_v/U = $r done" >&2
  done
done
{
  printf '| U_v/U |'; for c in "${cells[@]}"; do printf ' cell %s L: success, mean time, mean path |' "$c"; done; echo
  printf '|---|'; for c in "${cells[@]}"; do printf -- '---|'; done; echo
  for r in "${ratios[@]}"; do
    printf '| %s |' "$r"
    for c in "${cells[@]}"; do
      python3 - "$out/chain-cell$c-ratio$r.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["summary"]
t = s["mean_time_to_target"]
print(" %.0f%% of %d, %s, %.1f L |" % (100 * s["success_rate"], s["trials"], "-" if t is None else "%.0f" % t, s["mean_path_length"]), end="")
PY
    done
    echo
  done
} > "$out/README-table.md"
cat "$out/README-table.md"
