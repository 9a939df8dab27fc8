#!/usr/bin/env bash
# Regenerates the shipped higher-level (chemotaxis) policies in assets/policies/ with this project's own
# trainer, over the shipped primitives. Usage: scripts/train-chemotaxis.sh [name ...] (default: all).
# With AUTHORS=1, the same policies in the authors' discretisation (the nodes layout, 4 / 8 points per
# link) over the primitives trained there: `<name>-authors` in assets/authors/ (`repro --authors`).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-target}/release/chemoswim
out=${RUNS:-runs}
ALL=("$@")
want() { [ ${#ALL[@]} -eq 0 ] && return 0; for w in "${ALL[@]}"; do [ "$w" = "$1" ] && return 0; done; return 1; }
suffix="" dest=assets/policies authors=()
if [ "${AUTHORS:-0}" = 1 ]; then suffix=-authors dest=assets/authors; fi
mkdir -p "$out" "$dest"
train() { # name robot hinges iterations seed extra...
  local name=$1 robot=$2 hinges=$3 iterations=$4 seed=$5; shift 5
  if [ -n "$suffix" ]; then
    local p=${robot}${hinges}-propel-authors
    [ "$robot" = flagellar ] && p=$p,${robot}${hinges}-reorient-authors
    authors=(--primitives "$p" --layout nodes --nf 4 --nq 8)
  fi
  "$bin" train high --robot "$robot" --hinges "$hinges" --iterations "$iterations" --seed "$seed" "$@" \
    "${authors[@]}" --out "$out/$name$suffix" --checkpoint-every 4
  local to=${DEST:-$dest}
  cp "$out/$name$suffix/policy.json" "$to/$name$suffix.json"
  for f in provenance.json curve.csv curve.svg; do cp "$out/$name$suffix/$f" "$to/$name$suffix.$f"; done
}
want flagellar9-chemotaxis && train flagellar9-chemotaxis flagellar 9 150 1 --disturbance 0.4
want ameboid20-chemotaxis && train ameboid20-chemotaxis ameboid 20 60 1 --disturbance 0.4
# scenario-specific policies: quiescent single source (static and moving sources), cellular vortices of
# about twice the swimming speed (U = 0.047). Not shipped: a ring trained in vortices of 2 U (0.011)
# is trapped from the start and gets no reward signal (60 iterations: mean reward ~0, never reached).
want flagellar9-static && train flagellar9-static flagellar 9 150 1
want flagellar9-vortex && train flagellar9-vortex flagellar 9 150 1 --vortex 0.1
# the Fig. 6 channel at d = 0.3 L, fine-tuned from the general policy (--init): reset-free, the
# source patch moves to the other end once reached. A channel step costs ~50 ms (the wall solves,
# ~10x free space), more while the chain is blocked, so 4 environments
# (assets/ppo/high-channel.json: high_config with num_envs 4) and 16 iterations: 1780 s under the
# rigid stroke (the default; commit 96dea4d, where --wall-stroke rigid was given explicitly, as
# below), 392 s under the compliant one, which the previously
# shipped policy was trained with. Not trained for the ring: its gait is wider than the passing gap
# (docs/channel.md), and a ring iteration costs ~4x a chain's.
want flagellar9-channel && train flagellar9-channel flagellar 9 16 1 --scenario constriction --value 0.3 \
  --init "$([ -n "$suffix" ] && echo "$dest/flagellar9-chemotaxis-authors.json" || echo flagellar9-chemotaxis)" --ppo assets/ppo/high-channel.json --wall-stroke rigid
# the chain as slow as the paper's (`repro --slow`, docs/vortex.md), into assets/slow/: over the
# primitives trained in its scaled boxes (scripts/train-pretrained.sh flagellar9-propel-slow
# flagellar9-reorient-slow), and over the slow propulsion beside the shipped turn
if [ -z "$suffix" ]; then
  want flagellar9-chemotaxis-slow && DEST=assets/slow train flagellar9-chemotaxis-slow flagellar 9 150 1 \
    --disturbance 0.4 --primitives flagellar9-propel-slow,flagellar9-reorient-slow
  want flagellar9-chemotaxis-slowstroke && DEST=assets/slow train flagellar9-chemotaxis-slowstroke flagellar 9 150 1 \
    --disturbance 0.4 --primitives flagellar9-propel-slow,flagellar9-reorient
fi
# Tried, not shipped: the ring in a quiescent fluid with 5x the iterations of ameboid20-chemotaxis
# (`train ameboid20-static ameboid 20 300 1`, 567 s; entropy 1.099 -> 0.63). On the static source
# (20 trials) it takes 1977 time units against 2016 (ameboid20-chemotaxis) and 2003 (coarse, no
# adjustment): for the ring the adjustment by one primitive barely matters.
exit 0
