#!/usr/bin/env bash
# The README's run command: install, build, and predict depth with the default model.
#   scripts/run.sh [IMAGE_OR_DIR] [OUTPUT_DIR]
# Without an input it uses frame 0 of ../shared's KITTI clip when present, else renders a
# TinyCity street frame with scat-synth.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
targets=(scat-predict scat-init-model scat-inspect)
[ -f tools/synth_main.cc ] && targets+=(scat-synth)
cmake --build "$BUILD_DIR" -j "$(nproc)" --target "${targets[@]}"
BIN="$BUILD_DIR/bin"

OUT=${2:-out/run}
mkdir -p "$OUT"
INPUT=${1:-}
if [ -z "$INPUT" ]; then
  KITTI=../shared/data/kitti_raw_clip/2011_09_26/2011_09_26_drive_clip_sync/image_02/data/0000000000.png
  if [ -f "$KITTI" ]; then
    INPUT=$KITTI
  elif [ -x "$BIN/scat-synth" ]; then
    "$BIN/scat-synth" --output "$OUT/tinycity" --sequences 1 --frames 1 --width 640 --height 192 --seed 1 >/dev/null
    INPUT=$(find "$OUT/tinycity" -path '*image_02/data/*.png' | sort | head -n1)
  else
    echo "run.sh: give an image or folder: scripts/run.sh IMAGE_OR_DIR [OUTPUT_DIR]" >&2
    exit 2
  fi
fi

MODEL=models/default.ckpt
if [ ! -f "$MODEL" ]; then
  MODEL=models/untrained.ckpt
  if [ ! -f "$MODEL" ]; then
    echo "run.sh: no trained default model is shipped yet; creating an UNTRAINED one at $MODEL"
    "$BIN/scat-init-model" --output "$MODEL" --seed 0
  fi
fi

echo "run.sh: model $MODEL"
"$BIN/scat-inspect" "$MODEL" | head -n 20
"$BIN/scat-predict" --model "$MODEL" --input "$INPUT" --output "$OUT"
echo "run.sh: depth for $INPUT written to $OUT (<name>.npy, <name>_depth.png, <name>_color.png)"
