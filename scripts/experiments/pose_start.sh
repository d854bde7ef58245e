#!/usr/bin/env bash
# Does a pose network pre-trained on exact poses stop self-supervised fine-tuning from wrecking
# a supervised depth network? (issues "Depth that sees the truck next to you" §2 and "Evidence
# that SCAT hardens a model" §1.) On TinyCity, from the same supervised depth pre-training:
#   fresh_pose   mode baseline from the depth-only pre-training, a fresh pose network
#                (FREEZE pose-only steps first), as table1.sh did
#   exact_pose   mode baseline from a pre-training that also fitted the pose network to the
#                exact poses (loss.pose_weight 1, model.pose_translation_gain 100)
#   scratch      mode baseline from random weights (the reference point of no pre-training)
#   exact_pose_long  exact_pose for LONG_STEPS (default 1400, 20 epochs): does the curve
#                reach a plateau (under 2 % change over the last quarter)? Not in the default RUNS
# Each writes TinyCity validation abs_rel at every epoch end (log.jsonl "val_*"); the summary
# JSON per run and docs/results/pose_start.md are written from whatever runs exist. Resumable:
# a finished run has <run>/done, a killed run continues from its last.ckpt.
#
#   scripts/experiments/pose_start.sh
#   STEPS=800 RUNS="exact_pose" scripts/experiments/pose_start.sh
#   RUNS="exact_pose_long" scripts/experiments/pose_start.sh
set -euo pipefail
cd "$(dirname "$0")/../.."

BUILD_DIR=${BUILD_DIR:-build}
OUT=${OUT:-out/pose_start}
W=${W:-128}
H=${H:-64}
STEPS=${STEPS:-400}
LONG_STEPS=${LONG_STEPS:-1400}
PRETRAIN_STEPS=${PRETRAIN_STEPS:-300}
FREEZE=${FREEZE:-50}
BATCH=${BATCH:-4}
SEED=${SEED:-1}
RUNS=${RUNS:-"fresh_pose exact_pose scratch"}
RESULTS=${RESULTS:-docs/results/pose_start.md}
BIN="$BUILD_DIR/bin"

if [ -z "${SKIP_BUILD:-}" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)" --target scat-synth scat-train
fi
mkdir -p "$OUT/summary" "$(dirname "$RESULTS")"
DATA="$OUT/tinycity"
if [ ! -f "$DATA/splits/train_files.txt" ]; then
  "$BIN/scat-synth" --output "$DATA" --sequences 40 --frames 12 --width "$W" --height "$H" --seed 2026 --no-stereo \
    --min-speed 0.5
fi
common="--data $DATA --set model.width=$W --set model.height=$H --set train.batch_size=$BATCH --set train.seed=$SEED \
--set train.epochs=1000 --set data.val_max_images=40 --set output.log_every_steps=10"

train() {  # run folder, overrides...
  local run=$1; shift
  [ -f "$run/done" ] && return 0
  if [ -f "$run/last.ckpt" ]; then
    "$BIN/scat-train" --resume --output "$run"
  else
    # shellcheck disable=SC2086
    "$BIN/scat-train" $common --output "$run" "$@"
  fi
  echo ok > "$run/done"
}

# The two pre-trainings: the same depth objective and steps, with and without the pose loss.
train "$OUT/runs/pretrain_depth" --set train.mode=supervised --set train.max_steps="$PRETRAIN_STEPS"
train "$OUT/runs/pretrain_depth_pose" --set train.mode=supervised --set train.max_steps="$PRETRAIN_STEPS" \
  --set loss.pose_weight=1 --set model.pose_translation_gain=100

for r in $RUNS; do
  case "$r" in
    fresh_pose) train "$OUT/runs/$r" --set train.mode=baseline --set train.max_steps="$STEPS" \
      --set model.init_checkpoint="$OUT/runs/pretrain_depth/last.ckpt" --set train.freeze_depth_steps="$FREEZE" ;;
    exact_pose) train "$OUT/runs/$r" --set train.mode=baseline --set train.max_steps="$STEPS" \
      --set model.init_checkpoint="$OUT/runs/pretrain_depth_pose/last.ckpt" --set model.pose_translation_gain=100 ;;
    scratch) train "$OUT/runs/$r" --set train.mode=baseline --set train.max_steps="$STEPS" ;;
    exact_pose_long) train "$OUT/runs/$r" --set train.mode=baseline --set train.max_steps="$LONG_STEPS" \
      --set model.init_checkpoint="$OUT/runs/pretrain_depth_pose/last.ckpt" --set model.pose_translation_gain=100 \
      --set output.checkpoint_every_steps=70 ;;
    *) echo "unknown run $r" >&2; exit 2 ;;
  esac
done

/usr/bin/python3 - "$OUT" "$RESULTS" "W=$W H=$H STEPS=$STEPS PRETRAIN_STEPS=$PRETRAIN_STEPS FREEZE=$FREEZE BATCH=$BATCH SEED=$SEED" <<'PY'
import json, os, sys
out, results, budget = sys.argv[1:4]
def curve(run):
    p = os.path.join(out, "runs", run, "log.jsonl")
    if not os.path.exists(p):
        return None
    rows = [json.loads(l) for l in open(p) if l.strip()]
    by_step = {}  # a resumed run may validate a step twice: keep the last
    for r in rows:
        if "val_abs_rel" in r:
            by_step[r["step"]] = (r["step"], r["val_abs_rel"], r.get("val_a1"))
    return [by_step[s] for s in sorted(by_step)]
names = ["pretrain_depth", "pretrain_depth_pose", "fresh_pose", "exact_pose", "scratch", "exact_pose_long"]
lines = ["# Self-supervised fine-tuning from a supervised start: fresh against pre-trained pose network", "",
         "Written by `scripts/experiments/pose_start.sh` (do not edit by hand). TinyCity validation split, "
         f"annotated depth, median scaling. Budget: `{budget}`.", "",
         "| run | validation abs_rel at each epoch end (step: value) | last | best | change over the last quarter |",
         "|---|---|---|---|---|"]
def last_quarter(c):
    # Relative change of abs_rel from the first validation at or after 3/4 of the last step to
    # the last one (negative: still improving); the plateau test is |change| < 2 %.
    end = c[-1][0]
    start = next(v for s, v, _ in c if s >= 0.75 * end)
    return (c[-1][1] - start) / start
for n in names:
    c = curve(n)
    if not c:
        lines.append(f"| {n} | not run | | | |")
        continue
    json.dump({"run": n, "curve": c}, open(os.path.join(out, "summary", n + ".json"), "w"))
    pts = ", ".join(f"{s}: {v:.3f}" for s, v, _ in c)
    q = last_quarter(c)
    lines.append(f"| {n} | {pts} | {c[-1][1]:.3f} | {min(v for _, v, _ in c):.3f} | {100 * q:+.1f} %"
                 f"{' (plateau)' if abs(q) < 0.02 and len(c) >= 4 else ''} |")
tmp = results + ".tmp"
open(tmp, "w").write("\n".join(lines) + "\n")
os.replace(tmp, results)
print("\n".join(lines))
PY
