#!/usr/bin/env bash
# Regenerates the shipped lower-level policies in assets/policies/ with this project's own trainer.
# Usage: scripts/train-pretrained.sh [name ...]   (default: all; ameboid20-propel-authors, the ring in the
# authors' discretisation, goes to assets/authors/, the slow chain's to assets/slow/). Runs are
# sequential; each uses both cores.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-target}/release/chemoswim
out=${RUNS:-runs}
mkdir -p "$out" assets/policies
train() { # name robot hinges skill iterations seed extra... (DEST: where it goes, assets/policies)
  local name=$1 args=(--robot "$2" --hinges "$3" --skill "$4" --iterations "$5" --seed "$6")
  shift 6
  "$bin" train low "${args[@]}" "$@" --out "$out/$name" --checkpoint-every 50 --resume 2>/dev/null \
  || "$bin" train low "${args[@]}" "$@" --out "$out/$name" --checkpoint-every 50
  copy "$name" "${DEST:-assets/policies}"
}
copy() { # name dest: the run's policy, provenance and curve beside the shipped ones
  cp "$out/$1/policy.json" "$2/$1.json"
  for f in provenance.json curve.csv curve.svg; do cp "$out/$1/$f" "$2/$1.$f"; done
}
ALL=("$@")
want() { [ ${#ALL[@]} -eq 0 ] && return 0; for w in "${ALL[@]}"; do [ "$w" = "$1" ] && return 0; done; return 1; }
want flagellar9-propel && train flagellar9-propel flagellar 9 propel 800 1
want flagellar9-reorient && train flagellar9-reorient flagellar 9 reorient 800 1
want flagellar4-propel && train flagellar4-propel flagellar 4 propel 300 1
want flagellar4-reorient && train flagellar4-reorient flagellar 4 reorient 300 1
# the chain as slow as the paper's (`repro --slow`, docs/vortex.md): every box scaled by 0.4
mkdir -p assets/slow
want flagellar9-propel-slow && DEST=assets/slow train flagellar9-propel-slow flagellar 9 propel 600 1 --box-scale 0.4
want flagellar9-reorient-slow && DEST=assets/slow train flagellar9-reorient-slow flagellar 9 reorient 800 1 --box-scale 0.4
# the ring in two stages: it learns to swim in the hinge box (the default, with its stop barrier),
# turning on a circle of ~1 L (the pressure reward is indifferent to turning, lab/ring-mirror/);
# fine-tuned with a rotation penalty it swims straight (lab/ring-straight/). Stage 1 is kept in
# lab/ring-straight/turning/ (the --init of stage 2); RING_STAGE1=0 starts from the kept one.
ring() { # name extra...
  # stage 1 of ameboid20-propel<suffix> is kept in lab/ring-straight/turning<suffix>
  local name=$1 stage1=lab/ring-straight/turning${1#ameboid20-propel}; shift
  if [ "${RING_STAGE1:-1}" != 0 ]; then
    "$bin" train low --robot ameboid --hinges 20 --skill propel --iterations 1200 --seed 1 "$@" \
      --out "$out/$name-turning" --checkpoint-every 50
    mkdir -p "$stage1"
    for f in policy.json provenance.json curve.csv; do cp "$out/$name-turning/$f" "$stage1/$f"; done
  fi
  "$bin" train low --robot ameboid --hinges 20 --skill propel --iterations "$RING_STRAIGHT" --seed 1 "$@" \
    --init "$stage1/policy.json" --rotation-penalty 200 --out "$out/$name" --checkpoint-every 50
}
RING_STRAIGHT=300
want ameboid20-propel && ring ameboid20-propel && copy ameboid20-propel assets/policies
want ameboid20-propel-authors && ring ameboid20-propel-authors --layout nodes --nf 4 --nq 8 \
  && copy ameboid20-propel-authors assets/authors
exit 0
