#!/usr/bin/env bash
# Exports the converged Table 1's SCAT model and the baseline of the same seed and budget as
# models/experiments/{scat,baseline}.ckpt (depth only, float16), with their evaluations stored
# in their metadata (scat-eval --store): TinyCity's unseen test drives clean and under the 18 x 5
# corruptions, and the real KITTI clip frames with LiDAR. The seed is the SCAT run with the
# lowest TinyCity *validation* abs_rel at its last step (SEED=2 on 2026-12-23: 0.298 against
# 0.313 and 0.307); the test columns play no part in the choice.
#
#   scripts/experiments/export_table1_models.sh          # after table1_converged.sh
set -euo pipefail
cd "$(dirname "$0")/../.."

BIN=${BUILD_DIR:-build}/bin
OUT=${OUT:-out/table1_converged}
SEED=${SEED:-2}
CLIP=../shared/data/kitti_raw_clip
mkdir -p models/experiments "$OUT/export"
for m in scat baseline; do
  # table1_converged.sh keeps runs in runs/steps<STEPS>/; the 2026-12-23 runs of seeds 1-3 were
  # made before that layout, directly in runs/.
  run="$OUT/runs/steps${STEPS:-280}/${m}_s$SEED"
  [ -f "$run/last.ckpt" ] || run="$OUT/runs/${m}_s$SEED"
  [ -f "$run/last.ckpt" ] || { echo "no run ${m}_s$SEED under $OUT/runs (run table1_converged.sh)" >&2; exit 2; }
  dst="models/experiments/$m.ckpt" tmp="$OUT/export/$m.ckpt"
  "$BIN/scat-export" --model "$run/last.ckpt" --output "$tmp" --fp16 --no-pose
  "$BIN/scat-eval" --model "$tmp" --data "$OUT/tinycity_test" --split "$OUT/tinycity_test/splits/test_files.txt" \
    --gt annotated --corruptions all --severities 1-5 --kittic "$OUT/tinycity_c" --store > "$OUT/export_$m.md"
  if [ -f "$OUT/clip_split.txt" ]; then
    "$BIN/scat-eval" --model "$tmp" --data "$CLIP" --split "$OUT/clip_split.txt" --gt velodyne --store >> "$OUT/export_$m.md"
  fi
  cp "$tmp" "$dst.tmp" && mv "$dst.tmp" "$dst"
  ls -l "$dst"
done
