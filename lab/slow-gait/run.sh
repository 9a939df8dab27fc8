#!/usr/bin/env bash
# Regenerates scale-0.4/ (README.md, last section): builds the chain with its box scaled
# (theta-scale.patch, in a temporary worktree of HEAD), trains its four policies with the shipped
# recipes and runs Fig. 5C at the paper's absolute U_v; then the same with the slow stroke and the
# shipped turn (the unpatched robot). ~15 min of training and ~15 min of trials on
# 2 cores. SCALE, ITERATIONS (propel, reorient, high) and TRIALS override the defaults (a smoke run:
# `ITERATIONS="2 2 2" TRIALS=1 lab/slow-gait/run.sh`).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
scale=${SCALE:-0.4}
read -r it_propel it_reorient it_high <<< "${ITERATIONS:-600 800 150}"
trials=${TRIALS:-30}
runs=runs/slow-$scale
out=lab/slow-gait/scale-$scale
tree=$(mktemp -d)
trap 'git -C "$root" worktree remove --force "$tree" >/dev/null 2>&1 || true' EXIT
git worktree add --detach --quiet "$tree" HEAD
git -C "$tree" apply "$root/lab/slow-gait/theta-scale.patch"
CARGO_TARGET_DIR=$root/target-slow cargo build --release --quiet --manifest-path "$tree/Cargo.toml" --bin chemoswim
bin=target-slow/release/chemoswim
export CHEMOSWIM_THETA_SCALE=$scale
mkdir -p "$runs" "$out"
low() { "$bin" --threads 1 train low --robot flagellar --hinges 9 --skill "$1" --iterations "$2" --seed 1 --out "$runs/$1-$scale"; }
low propel "$it_propel" &
low reorient "$it_reorient"
wait
P=$runs/propel-$scale/policy.json,$runs/reorient-$scale/policy.json
high() { "$bin" --threads 1 train high --robot flagellar --hinges 9 --iterations "$it_high" --seed 1 --primitives "$P" --out "$runs/$1-$scale" "${@:2}"; }
high chemotaxis --disturbance 0.4 &
high vortex --vortex 0.0385
wait
for name in propel reorient chemotaxis vortex; do
  cp "$runs/$name-$scale/curve.csv" "$out/$name-$scale.curve.csv"
  cp "$runs/$name-$scale/provenance.json" "$out/$name-$scale.provenance.json"
done
for p in F LF; do
  "$bin" eval low --robot flagellar --hinges 9 --primitive $p --policy "$runs/$([ $p = F ] && echo propel || echo reorient)-$scale/policy.json"
done > "$out/gaits.txt"
trial() { # name controller ratio (U_v = ratio x 0.017, the paper's speed)
  local uv
  uv=$(python3 -c "print(round($3 * 0.017, 6))")
  "$bin" --threads 1 eval high --robot flagellar --hinges 9 --scenario vortex --value "$uv" --trials "$trials" \
    --seed 1 --max-time 3000 --controller "$2" --primitives "$P" --json 2>/dev/null > "$runs/sweep-$1-$3.json"
}
ratios="0 0.5 1 1.5 2 2.5 3 3.5 4 5 6 8 10"
for r in $ratios; do trial "chemotaxis-$scale" "$runs/chemotaxis-$scale/policy.json" "$r"; done &
for r in 0 0.5 1 1.5 2 2.5 3; do trial "vortex-$scale" "$runs/vortex-$scale/policy.json" "$r"; done
trial coarse coarse 0
wait
# the slow stroke with the shipped (fast) turn: the propel policy above in the unpatched robot (its
# cycle lies inside the small box) with the shipped reorientation primitive, a higher level
# retrained over the pair
unset CHEMOSWIM_THETA_SCALE
cargo build --release --quiet --bin chemoswim
full=${CARGO_TARGET_DIR:-target}/release/chemoswim
H=$runs/propel-$scale/policy.json,flagellar9-reorient
"$full" --threads 2 train high --robot flagellar --hinges 9 --iterations "$it_high" --seed 1 --disturbance 0.4 \
  --primitives "$H" --out "$runs/hybrid-$scale"
cp "$runs/hybrid-$scale/curve.csv" "$out/hybrid-$scale.curve.csv"
cp "$runs/hybrid-$scale/provenance.json" "$out/hybrid-$scale.provenance.json"
for r in $ratios; do
  uv=$(python3 -c "print(round($r * 0.017, 6))")
  "$full" --threads 2 eval high --robot flagellar --hinges 9 --scenario vortex --value "$uv" --trials "$trials" \
    --seed 1 --max-time 3000 --controller "$runs/hybrid-$scale/policy.json" --primitives "$H" --json 2>/dev/null \
    > "$runs/sweep-hybrid-$scale-$r.json"
done
python3 - "$runs" "$scale" "$out/fig5c.csv" $ratios <<'EOF'
import json, sys
runs, scale, dest, *ratios = sys.argv[1:]
rows = ["controller,ratio_to_paper_U,U_v,trials,reached_by_1000,reached_by_2000,reached_by_3000,mean_time_to_target,never_left_start_cell"]
for ctrl in (f"chemotaxis-{scale}", f"vortex-{scale}", "coarse", f"hybrid-{scale}"):
    for r in ratios:
        try:
            d = json.load(open(f"{runs}/sweep-{ctrl}-{r}.json"))
        except FileNotFoundError:
            continue
        t = d["trials"]
        by = lambda T: sum(1 for x in t if x["success"] and x["time_to_target"] <= T)
        mt = d["summary"]["mean_time_to_target"]
        never = sum(1 for x in t if x.get("left_start_cell") is False)
        rows.append(f"{ctrl},{r},{d['config']['scenario'].get('uv', 0.0)},{len(t)},{by(1000)},{by(2000)},{by(3000)},{'' if mt is None else round(mt, 1)},{never}")
open(dest, "w").write("\n".join(rows) + "\n")
EOF
echo "wrote $out"
