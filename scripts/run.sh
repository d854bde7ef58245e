#!/usr/bin/env bash
# The README's run command: install, build, predict depth with the default model, then serve
# it: scat-serve on the default model, wait until ready, send the frames with scat-client,
# write the depth images, run a short stress test, print the metrics URL, stop cleanly.
#   scripts/run.sh [IMAGE_OR_DIR] [OUTPUT_DIR]
# Without an input it serves three TinyCity street frames rendered by scat-synth and, when
# ../shared is there, the real KITTI clip's left-camera frames.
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
# Without an input: a few TinyCity street frames rendered by scat-synth, and the real KITTI
# clip's left-camera frames when ../shared is there (read in place).
SERVE_INPUTS=()
if [ -z "$INPUT" ]; then
  if [ -x "$BIN/scat-synth" ]; then
    [ -d "$OUT/tinycity" ] || "$BIN/scat-synth" --output "$OUT/tinycity" --sequences 1 --frames 3 --width 640 --height 192 \
      --seed 1 --no-stereo >/dev/null
    SERVE_INPUTS+=("$(dirname "$(find "$OUT/tinycity" -path '*image_02/data/*.png' | sort | head -n1)")")
  fi
  KITTI_DIR=../shared/data/kitti_raw_clip/2011_09_26/2011_09_26_drive_clip_sync/image_02/data
  [ -d "$KITTI_DIR" ] && SERVE_INPUTS+=("$KITTI_DIR")
  if [ ${#SERVE_INPUTS[@]} -eq 0 ]; then
    echo "run.sh: give an image or folder: scripts/run.sh IMAGE_OR_DIR [OUTPUT_DIR]" >&2
    exit 2
  fi
  # The in-process prediction and the stress test use the last folder's first frame (KITTI
  # frame 0 when the clip is there).
  INPUT=$(find "${SERVE_INPUTS[-1]}" -maxdepth 1 -type f -name '*.png' | sort | head -n1)
else
  SERVE_INPUTS=("$INPUT")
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
mkdir -p "$OUT"
"$BIN/scat-inspect" "$MODEL" > "$OUT/model_metadata.json"  # not piped into head: pipefail + SIGPIPE
head -n 20 "$OUT/model_metadata.json"
echo "  ... (all of it in $OUT/model_metadata.json)"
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
i=0
for input in "${SERVE_INPUTS[@]}"; do
  i=$((i + 1))
  "$BIN/scat-client" estimate --server "127.0.0.1:$PORT" --input "$input" --output "$OUT/served/$i" --format png16,npy,color
  echo "run.sh: served depth for $input written to $OUT/served/$i"
done
FRAME=$INPUT
[ -d "$INPUT" ] && FRAME=$(find "$INPUT" -maxdepth 1 -type f \( -name '*.png' -o -name '*.jpg' \) | sort | head -n1)
"$BIN/scat-client" stress --server "127.0.0.1:$PORT" --input "$FRAME" --corruptions fog,motion_blur,jpeg_compression --severities 1,5
# Debian's python3 is there (setup.sh installs python3-grpcio); curl may not be.
SERIES=$(/usr/bin/python3 -c 'import sys, urllib.request
text = urllib.request.urlopen(sys.argv[1], timeout=10).read().decode()
print(sum(1 for line in text.splitlines() if line.startswith("scat_")))' "http://127.0.0.1:$METRICS_PORT/metrics")
echo "run.sh: metrics at http://127.0.0.1:$METRICS_PORT/metrics ($SERIES scat_ samples now)"
kill -TERM "$SERVE_PID"
wait "$SERVE_PID"
trap - EXIT
echo "run.sh: served depth written to $OUT/served; scat-serve stopped cleanly (log: $SERVE_LOG)"
