#!/usr/bin/env bash
# scatdepth against eager PyTorch in the same run (issue "Speed against what a user would pick
# instead"): the depth forward (640x192, batch 1) and the baseline training step (batch 4 at
# each size), ours (bench-depth-forward's fast path and plain module, bench-train-step) and
# the Python twin (bench/python/monodepth2_twin.py, Debian's python3-torch), alternated
# ROUNDS times so that both see the same machine, with the same thread count. Prints each
# round and the ratio of the medians: forward ms ours / twin (< 1: we are faster; with bf16
# where the CPU has it, ours in bf16 against the twin's fp32) and training images/s ours / twin
# (> 1: we are faster); where the CPU has bf16, the training step in mixed precision too, ours
# (train.precision=bf16) against the twin in fp32 and the twin under torch.autocast.
#
#   bench/compare_pytorch.sh                      # ROUNDS=3 THREADS=2 SIZES="320x96 640x192"
#   ROUNDS=5 SIZES=320x96 bench/compare_pytorch.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-build/bin}
ROUNDS=${ROUNDS:-3}
THREADS=${THREADS:-2}
SIZES=${SIZES:-"320x96 640x192"}
ITERS=${ITERS:-10}
STEPS=${STEPS:-6}
PY=${PY:-/usr/bin/python3}
TWIN=bench/python/monodepth2_twin.py
"$PY" -c "import torch" 2>/dev/null || { echo "compare_pytorch.sh: $PY has no torch (apt-get install python3-torch)" >&2; exit 77; }
for b in bench-depth-forward bench-train-step; do
  [ -x "$BIN/$b" ] || { echo "compare_pytorch.sh: build $BIN/$b first" >&2; exit 2; }
done
OUT=$(mktemp)
trap 'rm -f "$OUT"' EXIT

for r in $(seq "$ROUNDS"); do
  # The first "1" row is fp32 (plain, fast); the second, where the CPU has bf16, the bf16 row.
  line=$("$BIN/bench-depth-forward" --threads "$THREADS" --iters "$ITERS" --batches 1 |
    awk '$1 == "1" {n++; if (n == 1) {p = $2; f = $3} else {b = $3}} END {print p, f, (b == "" ? "none" : b)}')
  read -r plain fast bf16 <<< "$line"
  twin=$("$PY" "$TWIN" forward --width 640 --height 192 --batch 1 --iters "$ITERS" --threads "$THREADS" |
    "$PY" -c "import json,sys; print(json.load(sys.stdin)['ms_per_frame'])")
  if [ "$bf16" = none ]; then
    echo "forward $r ours_fast_ms $fast ours_plain_ms $plain twin_ms $twin" | tee -a "$OUT"
  else
    echo "forward $r ours_fast_ms $fast ours_plain_ms $plain ours_bf16_ms $bf16 twin_ms $twin" | tee -a "$OUT"
  fi
  for size in $SIZES; do
    w=${size%x*}; h=${size#*x}
    ours=$("$BIN/bench-train-step" --sizes "$size" --modes baseline --layouts nchw --batch 4 --steps "$STEPS" \
      --threads "$THREADS" | awk -v s="$size" '$1 == s && $3 == "baseline" {print $4}')
    twin=$("$PY" "$TWIN" train --width "$w" --height "$h" --batch 4 --steps "$STEPS" --threads "$THREADS" |
      "$PY" -c "import json,sys; print(json.load(sys.stdin)['images_per_s'])")
    if [ "$bf16" = none ]; then
      echo "train_$size $r ours_img_s $ours twin_img_s $twin" | tee -a "$OUT"
    else  # mixed precision on both sides: train.precision=bf16 and the twin under torch.autocast
      ours16=$("$BIN/bench-train-step" --sizes "$size" --modes baseline --layouts nchw --precisions bf16 --batch 4 \
        --steps "$STEPS" --threads "$THREADS" | awk -v s="$size" '$1 == s && $3 == "baseline" {print $4}')
      twin16=$("$PY" "$TWIN" train --width "$w" --height "$h" --batch 4 --steps "$STEPS" --threads "$THREADS" \
        --precision bf16 | "$PY" -c "import json,sys; print(json.load(sys.stdin)['images_per_s'])")
      echo "train_$size $r ours_img_s $ours twin_img_s $twin ours_bf16_img_s $ours16 twin_bf16_img_s $twin16" | tee -a "$OUT"
    fi
  done
done

"$PY" - "$OUT" "$ROUNDS" "$THREADS" <<'PY'
import statistics, sys
path, rounds, threads = sys.argv[1:4]
rows = {}
for line in open(path):
    f = line.split()
    rows.setdefault(f[0], []).append({f[i]: float(f[i + 1]) for i in range(2, len(f), 2)})
print(f"\nmedians of {rounds} alternated rounds, {threads} threads, same machine, same run:")
fw = rows.get("forward", [])
if fw:
    med = {k: statistics.median(r[k] for r in fw) for k in fw[0]}
    print(f"  forward 640x192 batch 1: ours {med['ours_fast_ms']:.1f} ms (plain module {med['ours_plain_ms']:.1f}), "
          f"PyTorch twin {med['twin_ms']:.1f} ms: ratio {med['ours_fast_ms'] / med['twin_ms']:.3f} "
          f"(plain {med['ours_plain_ms'] / med['twin_ms']:.3f}; target <= 0.5)")
    if "ours_bf16_ms" in med:
        print(f"  forward 640x192 batch 1, bf16: ours {med['ours_bf16_ms']:.1f} ms against the twin's fp32: ratio "
              f"{med['ours_bf16_ms'] / med['twin_ms']:.3f} (target <= 0.25)")
    else:
        print("  bf16: this CPU has no native bfloat16; not measured")
for k, v in rows.items():
    if not k.startswith("train_"): continue
    ours = statistics.median(r["ours_img_s"] for r in v)
    twin = statistics.median(r["twin_img_s"] for r in v)
    print(f"  train {k[6:]} batch 4 baseline: ours {ours:.2f} img/s, PyTorch twin {twin:.2f} img/s: "
          f"ratio {ours / twin:.2f} (target >= 2)")
    if "ours_bf16_img_s" in v[0]:
        o16 = statistics.median(r["ours_bf16_img_s"] for r in v)
        t16 = statistics.median(r["twin_bf16_img_s"] for r in v)
        print(f"  train {k[6:]} batch 4 baseline, bf16 (mixed): ours {o16:.2f} img/s: {o16 / twin:.2f}x the twin's fp32, "
              f"{o16 / t16:.2f}x the twin under autocast ({t16:.2f} img/s); {o16 / ours:.2f}x our fp32")
PY
