#!/usr/bin/env bash
# Regenerates the logs of this folder (the diagnostic debug_ring_peristalsis; ~20 min on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet --example debug_ring_peristalsis
ex=${CARGO_TARGET_DIR:-target}/release/examples/debug_ring_peristalsis
out=lab/ring-peristalsis
{
  for ends in 20,90,160 18,60,162 15,45,165 13,31,167; do
    for a in 0.1 0.2; do for w in 1 1.5; do for m in -1 1; do
      "$ex" free $a $w $m 600 0 0 $ends
    done; done; done
  done
} > "$out/free.log"
for ends in 20,90,160 18,60,162; do "$ex" straight:0.159155 0.1 1.5 -1 600 0 0 $ends; done > "$out/straight-0.159.log" &
"$ex" fig6:0.159155 0.1 1.5 -1 6000 0 0 20,90,160 > "$out/fig6-0.159-ends20.log"
wait
"$ex" fig6:0.159155 0.1 1.5 -1 6000 0 0 18,60,162 > "$out/fig6-0.159-ends18.log" &
"$ex" fig6:0.159155 0.1 1.5 -1 6000 0 3 18,60,162 > "$out/fig6-0.159-ends18-steered.log"
wait
"$ex" fig6:0.127324 0.1 1.5 -1 6000 0 0 18,60,162 > "$out/fig6-0.127-ends18.log"
# started inside the throat (centroid at x = 0, centred in the gap)
"$ex" fig6:0.159155:0 0.1 1.5 -1 4000 0 0 18,60,162 > "$out/fig6-0.159-ends18-from-throat.log" &
"$ex" fig6:0.159155:0 0.1 1.5 -1 4000 0 0 20,90,160 > "$out/fig6-0.159-ends20-from-throat.log"
wait
# a constant turn towards the top wall (the upper side's wave weaker): the last line of each run
for b in -0.1 -0.2 -0.3 -0.5; do
  "$ex" fig6:0.159155 0.1 1.5 -1 6000 $b 0 18,60,162 | tail -n 1
done > "$out/fig6-0.159-ends18-bias.log"
