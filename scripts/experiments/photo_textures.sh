#!/usr/bin/env bash
# Photo textures against TinyCity's own, from random weights (issue "Depth that sees the truck
# next to you"; docs/results/photo_textures.md).
#
# Hypothesis: a depth network trained from random weights on TinyCity learns to recognise
# surfaces by TinyCity's procedural textures (its asphalt, brick, paint), which real images do
# not have; that is why its real-frame error grows as it fits TinyCity (docs/results/
# default_model.md, runs A-C). Swapping each drive's materials at random for tiles cropped
# from real photographs (the Udacity dashcam video: another camera, another country, never
# KITTI) takes that cue away. Prediction: at the same step, the photo arm is worse on
# TinyCity's own test drives and better on the real KITTI frames, and its real-frame error
# stops growing with the steps.
#
# Two arms with the same geometry, depth, poses, seeds and recipe (train-default.sh's stage
# 1: supervised, 320x96, batch 4, the camera look), run side by side with one thread each;
# each evaluated every CHECK steps (a resumed run continues exactly) on the real clip frames
# 0-14 (LiDAR, median scaling, and in metres) and on 100 photo-free TinyCity test frames.
# Resumable: rerun the script; finished evaluations are kept. Results:
# docs/results/photo_textures/<arm>_step<N>.json.
#
#   scripts/experiments/photo_textures.sh                 # STEPS="250 500 1000 1500 2000 3000"
#   SKIP_BUILD=1 STEPS="250 500" scripts/experiments/photo_textures.sh
#   ARMS=photo PROB=1.0 OUT=out/photo_p1 RESULTS_DIR=docs/results/photo_p1 scripts/experiments/photo_textures.sh
#   ARMS=photo PHOTO_EVERY=4 PHOTO_CROPS=8 OUT=out/photo_more RESULTS_DIR=docs/results/photo_more \
#     scripts/experiments/photo_textures.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD_DIR=${BUILD_DIR:-build}
OUT=${OUT:-out/photo_textures}
RESULTS_DIR=${RESULTS_DIR:-docs/results/photo_textures}
STEPS=${STEPS:-"250 500 1000 1500 2000 3000"}
ARMS=${ARMS:-"plain photo"}
PROB=${PROB:-0.5}
PHOTO_EVERY=${PHOTO_EVERY:-8}   # every Nth dashcam frame is a photograph
PHOTO_CROPS=${PHOTO_CROPS:-4}   # tiles cropped from each photograph
SEED=${SEED:-1}
W=320 H=96
SHARED=../shared/data
CLIP=$SHARED/kitti_raw_clip
DRIVE=2011_09_26/2011_09_26_drive_clip_sync
BIN="$BUILD_DIR/bin"
if [ -z "${SKIP_BUILD:-}" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)" --target scat-synth scat-train scat-eval scat-video-frames
fi
mkdir -p "$OUT/runs" "$RESULTS_DIR"

# 1. Photographs: every PHOTO_EVERY-th frame of the four Udacity dashcam clips.
EVERY=$PHOTO_EVERY VIDEOS="$SHARED/udacity_dashcam/video" scripts/udacity_photos.sh "$BIN" "$OUT/photos"

# 2. The two datasets: train-default.sh's TinyCity (600 road drives x 5 frames, seed 2026),
#    and the same drives with photo materials.
# The plain drives are made whatever ARMS says: every arm is scored on their test frames.
for arm in plain $ARMS; do
  data="$OUT/tinycity_$arm"
  [ -f "$data/splits/train_files.txt" ] && continue
  extra=()
  [ "$arm" = photo ] && extra=(--photo-textures "$OUT/photos" --photo-texture-prob "$PROB" --photo-crops "$PHOTO_CROPS")
  "$BIN/scat-synth" --output "$data" --sequences 600 --frames 5 --width $W --height $H --seed 2026 --preset road \
    --no-stereo --test-fraction 0.1 --val-fraction 0.05 "${extra[@]}"
done
head -n 100 "$OUT/tinycity_plain/splits/test_files.txt" > "$OUT/test_subset.txt"
for f in $(seq 0 14); do echo "$DRIVE $f l"; done > "$OUT/clip_eval.txt"

look=(--set augment.color_jitter_prob=0.8 --set augment.brightness=0.35 --set augment.contrast=0.35
      --set augment.saturation=0.4 --set augment.hue=0.1 --set augment.grayscale_prob=0.2
      --set augment.channel_shuffle_prob=0.3 --set augment.gamma=0.3 --set augment.blur_prob=0.3
      --set augment.blur_sigma_max=1.0 --set augment.noise_prob=0.3 --set augment.noise_std_max=0.03)

# 3. One arm: train to each step in turn, evaluate a copy of that checkpoint.
run_arm() {
  local arm=$1 run="$OUT/runs/$1"
  for step in $STEPS; do
    local name="${arm}_step${step}"
    [ -f "$RESULTS_DIR/$name.json" ] && continue
    if [ -f "$run/last.ckpt" ]; then
      "$BIN/scat-train" --resume --output "$run" --set train.max_steps="$step" > "$run.log.$step" 2>&1
    else
      "$BIN/scat-train" --data "$OUT/tinycity_$arm" --output "$run" --set model.width=$W --set model.height=$H \
        --set train.batch_size=4 --set train.epochs=1000 --set train.max_steps="$step" --set train.mode=supervised \
        --set train.seed="$SEED" --set train.threads=1 --set train.num_workers=1 --set data.val_max_images=40 \
        --set output.log_every_steps=50 --set output.checkpoint_every_steps=250 --set train.scheduler_step_epochs=8 \
        "${look[@]}" > "$run.log.$step" 2>&1
    fi
    cp "$run/last.ckpt" "$OUT/$name.ckpt"
    local ev="$OUT/eval/$name"
    mkdir -p "$OUT/eval"
    OMP_NUM_THREADS=1 "$BIN/scat-eval" --model "$OUT/$name.ckpt" --data "$CLIP" --split "$OUT/clip_eval.txt" \
      --gt velodyne --json "$ev.clip.json" > "$ev.clip.log" 2>&1
    OMP_NUM_THREADS=1 "$BIN/scat-eval" --model "$OUT/$name.ckpt" --data "$CLIP" --split "$OUT/clip_eval.txt" \
      --gt velodyne --no-median-scaling --json "$ev.clip_metric.json" > "$ev.clip_metric.log" 2>&1
    OMP_NUM_THREADS=1 "$BIN/scat-eval" --model "$OUT/$name.ckpt" --data "$OUT/tinycity_plain" \
      --split "$OUT/test_subset.txt" --gt annotated --json "$ev.tinycity.json" > "$ev.tinycity.log" 2>&1
    /usr/bin/python3 - "$OUT/eval" "$name" "$RESULTS_DIR" "$arm" "$step" <<'PY'
import json, os, sys
ev, name, results, arm, step = sys.argv[1:6]
sys.path.insert(0, "scripts/experiments")
from eval_json import metrics
res = {"arm": arm, "step": int(step),
       "clip": metrics(os.path.join(ev, name + ".clip.json")),
       "clip_metric": metrics(os.path.join(ev, name + ".clip_metric.json")),
       "tinycity_plain_test": metrics(os.path.join(ev, name + ".tinycity.json"))}
tmp = os.path.join(results, name + ".json.tmp")
json.dump(res, open(tmp, "w"), indent=1)
os.replace(tmp, os.path.join(results, name + ".json"))
print(name, "clip abs_rel %.3f a1 %.3f near %.3f / %.3f metres %.3f tinycity %.3f" % (
    res["clip"]["abs_rel"], res["clip"]["a1"], res["clip"]["near"]["abs_rel"], res["clip"]["near"]["a1"],
    res["clip_metric"]["abs_rel"], res["tinycity_plain_test"]["abs_rel"]))
PY
  done
}
pids=()
for arm in $ARMS; do
  run_arm "$arm" > "$OUT/$arm.progress" 2>&1 &
  pids+=($!)
done
status=0
for p in "${pids[@]}"; do wait "$p" || status=1; done
cat "$OUT"/*.progress
exit $status
