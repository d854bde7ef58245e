#!/usr/bin/env bash
# The README's run command: install, build, predict depth with the default model, then serve
# it: scat-serve on the default model, wait until ready, send the frames with scat-client,
# write the depth images, run a short stress test, print the metrics URL, stop cleanly.
#   scripts/run.sh [IMAGE_OR_DIR] [OUTPUT_DIR]
# Without an input it uses frame 0 of ../shared's KITTI clip when present, else renders a
# TinyCity street frame with scat-synth.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
targets=(scat-predict scat-init-model scat-inspect scat-serve scat-client)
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

# --- the server (docs/server.md)
PORT=${SERVE_PORT:-50051}
METRICS_PORT=${SERVE_METRICS_PORT:-9090}
SERVE_LOG="$OUT/serve.log"
"$BIN/scat-serve" --model "$MODEL" --host 127.0.0.1 --port "$PORT" --metrics-host 127.0.0.1 \
    --metrics-port "$METRICS_PORT" --drain-grace-seconds 10 >"$SERVE_LOG" 2>&1 &
SERVE_PID=$!
trap 'kill -TERM $SERVE_PID 2>/dev/null || true' EXIT
echo "run.sh: scat-serve (pid $SERVE_PID) starting on 127.0.0.1:$PORT; waiting until ready"
for _ in $(seq 120); do
  if "$BIN/scat-client" health --server "127.0.0.1:$PORT" >/dev/null 2>&1; then break; fi
  if ! kill -0 "$SERVE_PID" 2>/dev/null; then echo "run.sh: scat-serve exited:" >&2; cat "$SERVE_LOG" >&2; exit 1; fi
  sleep 1
done
"$BIN/scat-client" health --server "127.0.0.1:$PORT"
"$BIN/scat-client" estimate --server "127.0.0.1:$PORT" --input "$INPUT" --output "$OUT/served" --format png16,npy,color
FRAME=$INPUT
[ -d "$INPUT" ] && FRAME=$(find "$INPUT" -maxdepth 1 -type f \( -name '*.png' -o -name '*.jpg' \) | sort | head -n1)
"$BIN/scat-client" stress --server "127.0.0.1:$PORT" --input "$FRAME" --corruptions fog,motion_blur,jpeg_compression --severities 1,5
echo "run.sh: metrics at http://127.0.0.1:$METRICS_PORT/metrics ($(curl -s "http://127.0.0.1:$METRICS_PORT/metrics" 2>/dev/null | grep -c '^scat_') scat_ series)"
kill -TERM "$SERVE_PID"
wait "$SERVE_PID"
trap - EXIT
echo "run.sh: served depth written to $OUT/served; scat-serve stopped cleanly (log: $SERVE_LOG)"
