#!/usr/bin/env bash
# Table 1 from a converged baseline, over several seeds (issue "Evidence that SCAT hardens a
# model" §1, §2, §4). On TinyCity at 128x64:
#
#   pretrain   mode supervised, exact depth + exact poses (loss.pose_weight 1,
#              model.pose_translation_gain 100), PRETRAIN_STEPS steps, seed 1
#   base       mode baseline from `pretrain` for BASE_STEPS steps (Adam 1e-4, x0.1 after
#              BASE_DECAY_EPOCHS epochs), seed 1: the self-supervised baseline trained to its
#              plateau (docs/results/pose_start.md measured the curve); the report shows its
#              validation curve and the change over its last quarter
#   <model>_s<seed>  every model continues from `base` with the same data, STEPS steps
#              (Adam 1e-4, x0.1 after DECAY_EPOCHS epochs) and its own seed; `baseline` is the
#              control that only continues self-supervised training
#
# Each finished run is evaluated on TEST_DRIVES unseen TinyCity drives (a second dataset,
# another seed: every frame, all 18 corruptions x 5 severities) and on the real KITTI clip
# frames with LiDAR (18 x 5) when ../shared is there. The results go to RESULTS_DIR (JSON per
# run, committed), which is also what marks a run as done: the runner skips a run whose JSON
# exists, so the table can be filled over several sessions even when out/ is gone (the runs
# are deterministic: `base` is re-made bit-identically when needed). A killed run continues
# from its last.ckpt. The report (REPORT, default docs/results/table1.md) is written from whatever
# JSON exists. Another budget needs its own RESULTS_DIR and REPORT, e.g.
#   STEPS=840 DECAY_EPOCHS=8 RESULTS_DIR=docs/results/table1_long REPORT=docs/results/table1_long.md \
#     PLAN="baseline:1 scat:1 ada:1" scripts/experiments/table1_converged.sh
#
#   scripts/experiments/table1_converged.sh
#   PLAN="baseline:4 scat:4 ada:4" scripts/experiments/table1_converged.sh   # more seeds (model:seed)
#   REPORT_ONLY=1 scripts/experiments/table1_converged.sh
#   PLAN="scat_eps20:1 scat_eps60:1 scat_eps180:1 scat_kappa0.3:1 scat_kappa0.5:1" \
#     scripts/experiments/table1_converged.sh            # the sweeps (Tables 3-4 shape; κ 1 = cgs_only)
set -euo pipefail
cd "$(dirname "$0")/../.."

BUILD_DIR=${BUILD_DIR:-build}
OUT=${OUT:-out/table1_converged}
RESULTS_DIR=${RESULTS_DIR:-docs/results/table1_converged}
REPORT=${REPORT:-docs/results/table1.md}  # its hand-written reading: <REPORT without .md>_notes.md
W=${W:-128}
H=${H:-64}
BATCH=${BATCH:-4}
PRETRAIN_STEPS=${PRETRAIN_STEPS:-300}
BASE_STEPS=${BASE_STEPS:-980}
BASE_DECAY_EPOCHS=${BASE_DECAY_EPOCHS:-10}
STEPS=${STEPS:-280}
DECAY_EPOCHS=${DECAY_EPOCHS:-3}
TEST_DRIVES=${TEST_DRIVES:-10}
# The order runs are made in: the three seeds of the main rows first, then the ablations.
PLAN=${PLAN:-"baseline:1 scat:1 ada:1 baseline:2 scat:2 ada:2 baseline:3 scat:3 ada:3 da:1 cgs_only:1 sdn_only:1 noise:1 noise:2 noise:3"}
CLIP=../shared/data/kitti_raw_clip
DRIVE=2011_09_26/2011_09_26_drive_clip_sync
BIN="$BUILD_DIR/bin"
BUDGET="W=$W H=$H BATCH=$BATCH PRETRAIN_STEPS=$PRETRAIN_STEPS BASE_STEPS=$BASE_STEPS BASE_DECAY_EPOCHS=$BASE_DECAY_EPOCHS STEPS=$STEPS DECAY_EPOCHS=$DECAY_EPOCHS TEST_DRIVES=$TEST_DRIVES"

report() {
  /usr/bin/python3 scripts/experiments/table1_converged_report.py --results-dir "$RESULTS_DIR" \
    --output "$REPORT" --budget "$BUDGET"
}
if [ -n "${REPORT_ONLY:-}" ]; then report; exit 0; fi

if [ -z "${SKIP_BUILD:-}" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)" --target scat-synth scat-train scat-eval scat-corrupt
fi
mkdir -p "$OUT/runs" "$RESULTS_DIR"

# Data: the training set of pose_start.sh (28 training drives, 70 steps per epoch at batch 4)
# and a second set of unseen drives, every frame of which is a test image.
DATA="$OUT/tinycity"
if [ ! -f "$DATA/splits/train_files.txt" ]; then
  "$BIN/scat-synth" --output "$DATA" --sequences 40 --frames 12 --width "$W" --height "$H" --seed 2026 --no-stereo \
    --min-speed 0.5
fi
TEST="$OUT/tinycity_test"
if [ ! -f "$TEST/splits/test_files.txt" ]; then
  "$BIN/scat-synth" --output "$TEST" --sequences "$TEST_DRIVES" --frames 12 --width "$W" --height "$H" --seed 4242 \
    --no-stereo --min-speed 0.5 --test-fraction 1 --val-fraction 0
fi
if [ ! -d "$OUT/tinycity_c/fog" ]; then
  "$BIN/scat-corrupt" --input "$TEST" --split "$TEST/splits/test_files.txt" --output "$OUT/tinycity_c" \
    --corruption all --severity all --size 640x192
fi
HAVE_CLIP=""
if [ -d "$CLIP/$DRIVE" ]; then
  HAVE_CLIP=1
  CLIP_SPLIT="$OUT/clip_split.txt"
  for scan in "$CLIP/$DRIVE"/velodyne_points/data/*.bin; do
    f=$(basename "$scan" .bin)
    echo "$DRIVE $((10#$f)) l"
  done > "$CLIP_SPLIT"
  if [ ! -d "$OUT/clip_c/fog" ]; then
    "$BIN/scat-corrupt" --input "$CLIP" --split "$CLIP_SPLIT" --output "$OUT/clip_c" --corruption all --severity all --size 640x192
  fi
fi

common="--data $DATA --set model.width=$W --set model.height=$H --set train.batch_size=$BATCH \
--set train.epochs=1000 --set data.val_max_images=40 --set output.log_every_steps=10 --set model.pose_translation_gain=100"

train() {  # run folder, overrides... (resumes a killed run; a finished one has <run>/done)
  local run=$1; shift
  [ -f "$run/done" ] && return 0
  local start; start=$(date +%s)
  if [ -f "$run/last.ckpt" ]; then
    "$BIN/scat-train" --resume --output "$run"
  else
    # shellcheck disable=SC2086
    "$BIN/scat-train" $common --output "$run" "$@"
  fi
  # Wall seconds of this (last) invocation: a resumed run's time is only its last part.
  echo $(( $(date +%s) - start )) > "$run/done"
}

# shellcheck source=scripts/experiments/models.sh
source scripts/experiments/models.sh

evaluate() {  # checkpoint, data root, split, gt, corrupted folder, json (its scat-eval log goes to $OUT/eval)
  [ -f "$6" ] && return 0
  local log; log="$OUT/eval/$(basename "$6" .json).log"
  mkdir -p "$OUT/eval"
  if ! "$BIN/scat-eval" --model "$1" --data "$2" --split "$3" --gt "$4" --corruptions all --severities 1-5 \
    --kittic "$5" --json "$6.tmp" > "$log" 2>&1; then
    # RoboDepth's RR is undefined for a clean DEE >= 1: keep the clean metrics alone.
    "$BIN/scat-eval" --model "$1" --data "$2" --split "$3" --gt "$4" --json "$6.tmp" > "$log" 2>&1
  fi
  mv "$6.tmp" "$6"
}

evaluate_run() {  # checkpoint, run name: the unseen TinyCity drives, and the real clip when it is there
  evaluate "$1" "$TEST" "$TEST/splits/test_files.txt" annotated "$OUT/tinycity_c" "$RESULTS_DIR/eval/$2_tinycity.json"
  if [ -n "$HAVE_CLIP" ]; then
    evaluate "$1" "$CLIP" "$CLIP_SPLIT" velodyne "$OUT/clip_c" "$RESULTS_DIR/eval/$2_clip.json"
  fi
}

need_base() {  # makes pretrain and base when a run still needs them
  train "$OUT/runs/pretrain" --set train.mode=supervised --set train.max_steps="$PRETRAIN_STEPS" --set train.seed=1 \
    --set loss.pose_weight=1
  train "$OUT/runs/base" --set train.mode=baseline --set train.max_steps="$BASE_STEPS" --set train.seed=1 \
    --set train.scheduler_step_epochs="$BASE_DECAY_EPOCHS" --set model.init_checkpoint="$OUT/runs/pretrain/last.ckpt"
}

summarise() {  # run folder, name, model, seed -> RESULTS_DIR/<name>.json (written last: it marks the run done)
  /usr/bin/python3 - "$1" "$RESULTS_DIR" "$2" "$3" "$4" "$BUDGET" <<'PY'
import json, os, sys
run, results, name, model, seed, budget = sys.argv[1:7]
rows = [json.loads(l) for l in open(os.path.join(run, "log.jsonl")) if l.strip()]
val = {}
for r in rows:
    if "val_abs_rel" in r:
        val[r["step"]] = [r["step"], r["val_abs_rel"], r.get("val_a1")]
def load(p):
    p = os.path.join(results, "eval", p)
    return json.load(open(p)) if os.path.exists(p) else None
out = {"run": name, "model": model, "seed": int(seed) if seed else None, "budget": budget,
       "val_curve": [val[s] for s in sorted(val)],
       "wall_s": float(open(os.path.join(run, "done")).read().strip() or 0),
       "steps": max((r.get("step", 0) for r in rows), default=0),
       "tinycity": load(f"{name}_tinycity.json"), "clip": load(f"{name}_clip.json")}
ips = [r["images_per_s"] for r in rows if "images_per_s" in r]
out["images_per_s"] = sorted(ips)[len(ips) // 2] if ips else None
gc = os.path.join(run, "grad_cos.json")
out["grad_cos"] = json.load(open(gc)) if os.path.exists(gc) else None
tmp = os.path.join(results, name + ".json.tmp")
json.dump(out, open(tmp, "w"), indent=1)
os.replace(tmp, os.path.join(results, name + ".json"))
PY
}

mkdir -p "$RESULTS_DIR/eval"
if [ ! -f "$RESULTS_DIR/base.json" ]; then
  need_base
  evaluate_run "$OUT/runs/base/last.ckpt" base
  summarise "$OUT/runs/base" base baseline 1
  report
fi
for item in $PLAN; do
  m=${item%%:*}; seed=${item##*:}; name="${m}_s${seed}"
  [ -f "$RESULTS_DIR/$name.json" ] && continue
  run="$OUT/runs/steps$STEPS/$name"  # pretrain and base are shared by every budget
  if [ ! -f "$run/done" ]; then
    need_base
    # shellcheck disable=SC2046
    train "$run" $(settings "$m") --set train.seed="$seed" --set train.max_steps="$STEPS" \
      --set train.scheduler_step_epochs="$DECAY_EPOCHS" --set model.init_checkpoint="$OUT/runs/base/last.ckpt" \
      --set scat.ramp_steps=$((STEPS / 4)) --set scat.buffer_push_every_steps=$((STEPS / 10))
  fi
  evaluate_run "$run/last.ckpt" "$name"
  summarise "$run" "$name" "$m" "$seed"
  report
  echo "finished $name"
done
report
