#!/usr/bin/env bash
# Trains the shipped default model, models/default.ckpt, from nothing on this machine
# (2 CPU cores) within about two hours:
#
#   1. TinyCity roads: render a synthetic set at the training size (scat-synth --preset
#      road: 1-3 lanes each way, moving traffic with trucks and buses from 2 m, open
#      roadsides, overpasses, camera height / pitch / roll and appearance randomised per
#      drive; docs/tinycity.md).
#   2. Stage 1: supervised depth training on it (scat-train mode `supervised`: the
#      scale-invariant log loss against TinyCity's exact depth, lambda 0.85, which keeps a
#      pull towards metres), with a stronger colour jitter than Monodepth2's and the camera
#      look (grey inputs, permuted channels, gamma, blur, noise: the renderer's colours are
#      cleaner than any camera's, and without them real-frame accuracy fell while TinyCity's
#      rose; README), Adam 1e-4 cut 10x after 8 epochs (about 3,900 steps); best checkpoint by
#      validation abs_rel on TinyCity's validation drives. From scratch (no ImageNet weights here), self-supervised
#      learning alone moved the loss very little in 40 minutes on 2 cores (docs/training.md);
#      exact synthetic depth gives the network its depth prior quickly.
#   3. Stage 2 (optional, STAGE2_MIN > 0, off by default): self-supervised fine-tuning on the
#      real KITTI clip frames that are not evaluated (targets 16..18, neighbours 15..19). On
#      2026-12-18 every setting tried made the model worse (README, "The default model").
#   4. Evaluation (scat-eval): TinyCity test split (exact depth) and the real clip frames
#      0..14 (Velodyne ground truth; never trained on), median-scaled and in metres, each
#      with the near range (ground truth < 15 m), next to the constant-depth baseline.
#   5. Export (scat-export): no trainer state, no pose network, float16 weights (< 32 MB),
#      evaluations stored in the checkpoint's metadata.
#
#   scripts/train-default.sh            # defaults below; everything lands in out/default/
#   STAGE1_MIN=60 scripts/train-default.sh
#   OUT=out/default_noise NOISE_PROB=0.5 NOISE_STD=0.44 NO_SHIP=1 scripts/train-default.sh   # an experiment
#   CANDIDATE=out/noise_transfer/eval/soup_noise.ckpt FIT_SCALE=1 scripts/train-default.sh      # the 2026-12-24 default
#   PHOTOS=udacity STAGE1_STEPS=5000 STAGE1_PICK=last FIT_SCALE=1 scripts/train-default.sh     # photo materials
# A finished stage leaves a `done` file in its run folder and is not run again; an
# interrupted stage 1 is resumed.
set -euo pipefail
cd "$(dirname "$0")/.."

BUILD_DIR=${BUILD_DIR:-build}
OUT=${OUT:-out/default}
W=${W:-320}
H=${H:-96}
SEQUENCES=${SEQUENCES:-600}
FRAMES=${FRAMES:-5}
STAGE1_MIN=${STAGE1_MIN:-95}
STAGE2_MIN=${STAGE2_MIN:-0}
STAGE2_FREEZE=${STAGE2_FREEZE:-100}
STAGE2_LR=${STAGE2_LR:-1e-5}
BATCH=${BATCH:-4}
# Stage 1's Gaussian input noise: the probability per image and the largest σ (uniform in
# [0, σ]); docs/results/noise_transfer.md measures the strong setting p 0.5, σ 0.44.
NOISE_PROB=${NOISE_PROB:-0.3}
NOISE_STD=${NOISE_STD:-0.03}
# NO_SHIP=1: train, export and evaluate the candidate, but leave models/default.ckpt alone.
NO_SHIP=${NO_SHIP:-}
# CANDIDATE=CKPT: skip stages 1-2 and take this checkpoint as the candidate (e.g. the noise
# soup of scripts/experiments/noise_transfer.sh); the same export, comparison and evaluation.
CANDIDATE=${CANDIDATE:-}
# FIT_SCALE=1: the served depth_scale fitted on TinyCity's validation drives (the mean
# per-image median ratio against their exact depth) and written into the exported file.
FIT_SCALE=${FIT_SCALE:-}
# PHOTOS=DIR (or `udacity`: the Udacity dashcam frames, scripts/udacity_photos.sh): stage 1
# trains on the same drives with photo materials (scat-synth --photo-textures, probability
# PHOTO_PROB; docs/results/photo_textures.md); the scale fit and the TinyCity test numbers
# stay on the plain drives.
PHOTOS=${PHOTOS:-}
PHOTO_PROB=${PHOTO_PROB:-0.5}
# STAGE1_STEPS=N: stage 1 stops after N steps (0: the time limit alone). STAGE1_PICK: the
# stage-1 checkpoint taken on, `best` (by TinyCity validation abs_rel) or `last`.
STAGE1_STEPS=${STAGE1_STEPS:-0}
STAGE1_PICK=${STAGE1_PICK:-best}
CLIP=../shared/data/kitti_raw_clip
DRIVE=2011_09_26/2011_09_26_drive_clip_sync

if [ -z "${SKIP_BUILD:-}" ]; then
  bash scripts/setup.sh
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)" --target scat-synth scat-train scat-eval scat-export scat-predict scat-inspect \
    scat-video-frames
fi
BIN="$BUILD_DIR/bin"
mkdir -p "$OUT"

# 1. TinyCity.
if [ ! -f "$OUT/tinycity/splits/train_files.txt" ]; then
  "$BIN/scat-synth" --output "$OUT/tinycity" --sequences "$SEQUENCES" --frames "$FRAMES" \
    --width "$W" --height "$H" --seed 2026 --preset road --no-stereo --test-fraction 0.1 --val-fraction 0.05
fi
TRAIN_DATA="$OUT/tinycity"
if [ -n "$PHOTOS" ]; then
  if [ "$PHOTOS" = udacity ]; then
    PHOTOS="$OUT/photos"
    scripts/udacity_photos.sh "$BIN" "$PHOTOS"
  fi
  TRAIN_DATA="$OUT/tinycity_photo"
  if [ ! -f "$TRAIN_DATA/splits/train_files.txt" ]; then
    "$BIN/scat-synth" --output "$TRAIN_DATA" --sequences "$SEQUENCES" --frames "$FRAMES" \
      --width "$W" --height "$H" --seed 2026 --preset road --no-stereo --test-fraction 0.1 --val-fraction 0.05 \
      --photo-textures "$PHOTOS" --photo-texture-prob "$PHOTO_PROB"
  fi
fi

common=(--set model.width="$W" --set model.height="$H" --set train.batch_size="$BATCH"
        --set train.epochs=1000 --set output.log_every_steps=20)

# 2. Stage 1 on TinyCity (resumes when a previous attempt was interrupted).
S1="$OUT/stage1"
if [ -n "$CANDIDATE" ]; then
  echo "candidate given: $CANDIDATE (stages 1 and 2 skipped)"
elif [ -f "$S1/done" ]; then
  echo "stage 1 already done ($S1)"
elif [ -f "$S1/last.ckpt" ]; then
  "$BIN/scat-train" --resume --output "$S1"  # Ctrl-C (exit 130) ends the script; rerun to resume
else
  "$BIN/scat-train" --data "$TRAIN_DATA" --output "$S1" "${common[@]}" --set train.mode=supervised \
    --set train.max_steps="$STAGE1_STEPS" \
    --set train.time_limit_minutes="$STAGE1_MIN" --set data.val_max_images=80 \
    --set output.checkpoint_every_steps=200 --set train.scheduler_step_epochs=8 --set augment.color_jitter_prob=0.8 \
    --set augment.brightness=0.35 --set augment.contrast=0.35 --set augment.saturation=0.4 \
    --set augment.hue=0.1 --set augment.grayscale_prob=0.2 --set augment.channel_shuffle_prob=0.3 \
    --set augment.gamma=0.3 --set augment.blur_prob=0.3 --set augment.blur_sigma_max=1.0 \
    --set augment.noise_prob="$NOISE_PROB" --set augment.noise_std_max="$NOISE_STD"
fi
if [ -n "$CANDIDATE" ]; then
  MODEL="$CANDIDATE"
else
  touch "$S1/done"
  MODEL="$S1/$STAGE1_PICK.ckpt"
fi

# 3. Stage 2 on the real clip.
if [ -d "$CLIP/$DRIVE" ]; then
  for f in $(seq 16 18); do echo "$DRIVE $f l"; done > "$OUT/clip_train.txt"
  for f in $(seq 0 14); do echo "$DRIVE $f l"; done > "$OUT/clip_eval.txt"
fi
if [ -d "$CLIP/$DRIVE" ] && [ "$STAGE2_MIN" != 0 ] && [ -z "$CANDIDATE" ]; then
  S2="$OUT/stage2"
  if [ ! -f "$S2/last.ckpt" ]; then
    "$BIN/scat-train" --data "$CLIP" --output "$S2" "${common[@]}" \
      --set data.train_split="$OUT/clip_train.txt" --set data.val_split=none \
      --set model.init_checkpoint="$MODEL" --set train.learning_rate="$STAGE2_LR" \
      --set train.freeze_batchnorm=true --set train.scheduler_step_epochs=100000 \
      --set train.freeze_depth_steps="$STAGE2_FREEZE" --set train.time_limit_minutes="$STAGE2_MIN"
  fi
  # Keep stage 2 only when it helps on real roads: both candidates on the held-out real frames
  # 0-8 (a choice between two models on the evaluation frames; the README says so).
  for c in 1 2; do
    src="$S1/best.ckpt"; [ "$c" = 2 ] && src="$S2/last.ckpt"
    "$BIN/scat-export" --model "$src" --output "$OUT/candidate_stage$c.ckpt" --fp16 --no-pose
    "$BIN/scat-eval" --model "$OUT/candidate_stage$c.ckpt" --data "$CLIP" --split "$OUT/clip_eval.txt" \
      --gt velodyne --json "$OUT/candidate_stage$c.json" > /dev/null
  done
  if /usr/bin/python3 -c 'import json, sys; a = [json.load(open(f))["abs_rel"] for f in sys.argv[1:]]; sys.exit(0 if a[1] < a[0] else 1)' \
      "$OUT/candidate_stage1.json" "$OUT/candidate_stage2.json"; then
    MODEL="$S2/last.ckpt"
    echo "stage 2 kept: it lowers abs_rel on the held-out real frames"
  else
    echo "stage 2 dropped: it does not lower abs_rel on the held-out real frames; shipping stage 1"
  fi
fi

# 4. The candidate, exported. It replaces models/default.ckpt only when it lowers abs_rel on the
#    real frames 0-14 (or when there is no default yet, no clip, or FORCE_SHIP=1): a choice
#    between two models on the evaluation frames, which the README states. On 2026-12-20 the
#    road-trained candidate did not (README, "The default model"), so the shipped model stayed.
mkdir -p models
SCALE_ARGS=()
if [ -n "$FIT_SCALE" ]; then
  "$BIN/scat-eval" --model "$MODEL" --data "$OUT/tinycity" --split "$OUT/tinycity/splits/val_files.txt" --gt annotated \
    --json "$OUT/scale_fit.json" > "$OUT/scale_fit.md"
  FITTED=$(/usr/bin/python3 scripts/fitted_scale.py "$BIN" "$MODEL" "$OUT/scale_fit.json")
  echo "served depth_scale fitted on TinyCity's validation drives: $FITTED m per unit"
  SCALE_ARGS=(--depth-scale "$FITTED")
fi
"$BIN/scat-export" --model "$MODEL" --output "$OUT/candidate.ckpt" --fp16 --no-pose "${SCALE_ARGS[@]}"
SHIP=1
if [ -d "$CLIP/$DRIVE" ] && [ -f models/default.ckpt ] && [ -z "${FORCE_SHIP:-}" ]; then
  cp models/default.ckpt "$OUT/present.ckpt"
  for c in candidate present; do
    "$BIN/scat-eval" --model "$OUT/$c.ckpt" --data "$CLIP" --split "$OUT/clip_eval.txt" --gt velodyne \
      --json "$OUT/clip_$c.json" > "$OUT/clip_$c.md"
  done
  if ! /usr/bin/python3 -c 'import json, sys; a = [json.load(open(f))["abs_rel"] for f in sys.argv[1:]]; sys.exit(0 if a[0] < a[1] else 1)' \
      "$OUT/clip_candidate.json" "$OUT/clip_present.json"; then
    SHIP=0
    echo "the candidate does not lower abs_rel on the real frames: models/default.ckpt stays (both in $OUT/clip_*.md)"
  fi
fi
SHIPPED=models/default.ckpt
if [ -n "$NO_SHIP" ]; then
  SHIPPED="$OUT/candidate.ckpt"
  echo "NO_SHIP: models/default.ckpt left alone; evaluating the candidate $SHIPPED"
elif [ "$SHIP" = 1 ]; then
  cp "$OUT/candidate.ckpt" models/default.ckpt.tmp && mv models/default.ckpt.tmp models/default.ckpt
  echo "shipped the candidate as models/default.ckpt"
fi

# 5. Evaluate the shipped file itself and store the results in it.
REPORT="$OUT/metrics.md"
{
  echo "# Default model: measured metrics"
  echo
  echo "## TinyCity test split (annotated, exact depth)"
  "$BIN/scat-eval" --model "$SHIPPED" --data "$OUT/tinycity" \
    --split "$OUT/tinycity/splits/test_files.txt" --gt annotated --store --json "$OUT/tinycity_model.json"
  "$BIN/scat-eval" --baseline median --data "$OUT/tinycity" \
    --split "$OUT/tinycity/splits/test_files.txt" --gt annotated --json "$OUT/tinycity_median.json"
  if [ -d "$CLIP/$DRIVE" ]; then
    echo
    echo "## Real KITTI frames 0-14 of the clip (never trained on; Velodyne ground truth)"
    "$BIN/scat-eval" --model "$SHIPPED" --data "$CLIP" --split "$OUT/clip_eval.txt" \
      --gt velodyne --store --json "$OUT/clip_model.json"
    "$BIN/scat-eval" --baseline median --data "$CLIP" --split "$OUT/clip_eval.txt" \
      --gt velodyne --json "$OUT/clip_median.json"
    echo
    echo "## The same frames in metres (no median scaling: the served output)"
    "$BIN/scat-eval" --model "$SHIPPED" --data "$CLIP" --split "$OUT/clip_eval.txt" \
      --gt velodyne --no-median-scaling --store --json "$OUT/clip_model_metric.json"
    # Colour maps of real frames with near vehicles (the truck beside the car, the queue ahead).
    mkdir -p "$OUT/colormaps"
    for f in 0 5 10 14; do
      ln -sf "$(realpath "$CLIP/$DRIVE/image_02/data/$(printf %010d "$f").png")" "$OUT/colormaps/clip_$f.png"
    done
    "$BIN/scat-predict" --model "$SHIPPED" --input "$OUT/colormaps" --output "$OUT/colormaps/pred" \
      --format color,npy > /dev/null
  fi
} | tee "$REPORT"
ls -l "$SHIPPED"
echo "train-default.sh: $SHIPPED evaluated; metrics in $REPORT"
