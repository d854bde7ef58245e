#!/usr/bin/env bash
# Reproduces the shape of the SCAT paper's Table 1 and its ablation on data we have:
# trains baseline, da, ada, scat (and the ablations "CGS only", "SDN only") on TinyCity with
# the same step budget and seed, evaluates each on the clean TinyCity test split and on all
# 18 corruptions x 5 severities, and on the real KITTI clip (Velodyne GT) when ../shared is
# there, then writes docs/results/table1_short.md with the exact commands and budgets.
#
#   scripts/experiments/table1.sh                        # defaults below (about 1 h on 2 cores)
#   W=320 H=96 STEPS=3000 scripts/experiments/table1.sh  # a larger budget
#   MODELS="baseline scat" scripts/experiments/table1.sh
#
# The paper's models start from ImageNet weights; none can be downloaded here, so by default
# every model starts from one shared depth network pre-trained for PRETRAIN_STEPS steps with
# exact TinyCity depth (mode supervised; PRETRAIN_STEPS=0 trains from scratch), and the
# first FREEZE steps of each model train only its fresh pose network. CE is
# normalised by our own baseline's DEE table, not RoboDepth's MonoDepth2. Everything lands
# in $OUT; finished runs are reused.
set -euo pipefail
cd "$(dirname "$0")/../.."

BUILD_DIR=${BUILD_DIR:-build}
OUT=${OUT:-out/table1}
W=${W:-128}
H=${H:-64}
STEPS=${STEPS:-400}
PRETRAIN_STEPS=${PRETRAIN_STEPS:-400}
FREEZE=${FREEZE:-50}  # pose-only warm-up steps of every self-supervised model (after a pre-training)
BATCH=${BATCH:-4}
SEED=${SEED:-1}
SEQUENCES=${SEQUENCES:-10}
FRAMES=${FRAMES:-60}
EVAL_IMAGES=${EVAL_IMAGES:-24}
CLIP_IMAGES=${CLIP_IMAGES:-0}
MODELS=${MODELS:-"baseline da ada scat cgs_only sdn_only"}
RESULTS=${RESULTS:-docs/results/table1_short.md}
CLIP=../shared/data/kitti_raw_clip
DRIVE=2011_09_26/2011_09_26_drive_clip_sync
BIN="$BUILD_DIR/bin"

if [ -z "${SKIP_BUILD:-}" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)" --target scat-synth scat-train scat-eval scat-corrupt
fi
mkdir -p "$OUT" "$(dirname "$RESULTS")"

# Data: TinyCity at the training size, and its test split corrupted once (KITTI-C layout).
DATA="$OUT/tinycity"
if [ ! -f "$DATA/splits/test_files.txt" ]; then
  "$BIN/scat-synth" --output "$DATA" --sequences "$SEQUENCES" --frames "$FRAMES" --width "$W" --height "$H" --seed 2026 --no-stereo
fi
TEST_SPLIT="$OUT/test_subset.txt"
total=$(wc -l < "$DATA/splits/test_files.txt")
every=$(( EVAL_IMAGES > 0 && total > EVAL_IMAGES ? total / EVAL_IMAGES : 1 ))
awk -v s="$every" '(NR - 1) % s == 0' "$DATA/splits/test_files.txt" | head -n "$(( EVAL_IMAGES > 0 ? EVAL_IMAGES : total ))" > "$TEST_SPLIT"
if [ ! -d "$OUT/tinycity_c/fog" ]; then
  "$BIN/scat-corrupt" --input "$DATA" --split "$TEST_SPLIT" --output "$OUT/tinycity_c" --corruption all --severity all --size 640x192
fi
HAVE_CLIP=""
if [ -d "$CLIP/$DRIVE" ]; then
  HAVE_CLIP=1
  CLIP_SPLIT="$OUT/clip_split.txt"
  # Every frame with a Velodyne scan (the clip has scans for its first frames only).
  for scan in "$CLIP/$DRIVE"/velodyne_points/data/*.bin; do
    f=$(basename "$scan" .bin)
    echo "$DRIVE $((10#$f)) l"
  done | head -n "$(( CLIP_IMAGES > 0 ? CLIP_IMAGES : 100000 ))" > "$CLIP_SPLIT"
  if [ ! -d "$OUT/clip_c/fog" ]; then
    "$BIN/scat-corrupt" --input "$CLIP" --split "$CLIP_SPLIT" --output "$OUT/clip_c" --corruption all --severity all --size 640x192
  fi
fi

# shellcheck source=scripts/experiments/models.sh
source scripts/experiments/models.sh
common="--data $DATA --set model.width=$W --set model.height=$H --set train.batch_size=$BATCH --set train.seed=$SEED \
--set train.max_steps=$STEPS --set train.epochs=1000 --set data.val_max_images=20 --set output.log_every_steps=20 \
--set scat.ramp_steps=$((STEPS / 4 > 0 ? STEPS / 4 : 1)) --set scat.buffer_push_every_steps=$((STEPS / 10 > 0 ? STEPS / 10 : 1))"

init=""
if [ "$PRETRAIN_STEPS" -eq 0 ]; then FREEZE=0; fi
common="$common --set train.freeze_depth_steps=$FREEZE"
if [ "$PRETRAIN_STEPS" -gt 0 ]; then
  pre="$OUT/runs/pretrain"
  if [ ! -f "$pre/done" ]; then
    rm -rf "$pre"
    "$BIN/scat-train" --data "$DATA" --output "$pre" --set train.mode=supervised --set model.width="$W" --set model.height="$H" \
      --set train.batch_size="$BATCH" --set train.seed="$SEED" --set train.max_steps="$PRETRAIN_STEPS" --set train.epochs=1000 \
      --set data.val_max_images=20 --set output.log_every_steps=20
    echo 0 > "$pre/done"
  fi
  init="--set model.init_checkpoint=$pre/last.ckpt"
fi

for m in $MODELS; do
  run="$OUT/runs/$m"
  if [ ! -f "$run/done" ]; then
    rm -rf "$run"
    start=$(date +%s)
    # shellcheck disable=SC2046
    "$BIN/scat-train" $common $init $(settings "$m") --output "$run"
    echo $(( $(date +%s) - start )) > "$run/done"
  fi
done

# Clean + 18 x 5 corrupted evaluations (CE against our baseline is computed by the report).
evaluate() {  # model, data root, split, gt, corrupted folder, json
  if [ ! -f "$6" ] && [ ! -f "${6%.json}_clean.json" ]; then
    if ! "$BIN/scat-eval" --model "$OUT/runs/$1/last.ckpt" --data "$2" --split "$3" --gt "$4" --corruptions all \
      --severities 1-5 --kittic "$5" --json "$6" > "${6%.json}.log" 2>&1; then
      # RoboDepth's RR is undefined for a model whose clean DEE is >= 1: keep its clean metrics.
      tail -n 1 "${6%.json}.log"
      "$BIN/scat-eval" --model "$OUT/runs/$1/last.ckpt" --data "$2" --split "$3" --gt "$4" --json "${6%.json}_clean.json" > /dev/null
    fi
  fi
}
mkdir -p "$OUT/eval"
for m in $MODELS; do
  [ -f "$OUT/runs/$m/done" ] || continue
  evaluate "$m" "$DATA" "$TEST_SPLIT" annotated "$OUT/tinycity_c" "$OUT/eval/${m}_tinycity.json"
  if [ -n "$HAVE_CLIP" ]; then evaluate "$m" "$CLIP" "$CLIP_SPLIT" velodyne "$OUT/clip_c" "$OUT/eval/${m}_clip.json"; fi
done

/usr/bin/python3 scripts/experiments/table1_report.py --out "$OUT" --models "$MODELS" --results "$RESULTS" \
  --budget "W=$W H=$H PRETRAIN_STEPS=$PRETRAIN_STEPS FREEZE=$FREEZE STEPS=$STEPS BATCH=$BATCH SEED=$SEED SEQUENCES=$SEQUENCES FRAMES=$FRAMES EVAL_IMAGES=$EVAL_IMAGES"
echo "wrote $RESULTS"
