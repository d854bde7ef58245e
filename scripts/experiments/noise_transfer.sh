#!/usr/bin/env bash
# Does strong input noise during training carry TinyCity depth better to real roads? (issue
# "Depth that sees the truck next to you"; the hypothesis comes from table1_converged.sh, where
# the noise-trained rows scored better on the real KITTI clip than the baseline they started
# from while scoring worse on TinyCity.)
#
# From the default of 2026-12-18 (supervised on the TinyCity street at 320x96; shipped until the soup below replaced it), two
# arms with the same data, steps and seeds, differing only in the input noise:
#   control  the default recipe's augmentation (train-default.sh: colour jitter, camera look
#            with Gaussian noise p 0.3, σ ≤ 0.03)
#   noise    the same with Gaussian noise p 0.5, σ ≤ 0.44 (mean 0.22: the per-element RMS of
#            SCAT's ε = 135), fixed before any run (not tuned)
# Each arm: mode supervised, Adam LR constant, STEPS steps, seeds SEEDS. Evaluated on the real
# clip frames 0-14 (Velodyne, never trained on; median-scaled, gt < 15 m, and in metres) and on
# TinyCity road test drives. JSON per run in RESULTS_DIR (committed; a run with its JSON is
# skipped), the report docs/results/noise_transfer.md from whatever JSON exists.
#
#   scripts/experiments/noise_transfer.sh
#   SEEDS="1 2 3" scripts/experiments/noise_transfer.sh
#   SEEDS="1 2 3 4" REFIT="start noise_s1 noise_s2" scripts/experiments/noise_transfer.sh
#   SEEDS="1 2" ARMS="control noise noise_bf16" SOUPS= scripts/experiments/noise_transfer.sh
#   SEEDS="1 2" ARMS="noise noise_photo" SOUPS= PHOTOS=out/photo_textures/photos scripts/experiments/noise_transfer.sh
set -euo pipefail
cd "$(dirname "$0")/../.."

BUILD_DIR=${BUILD_DIR:-build}
OUT=${OUT:-out/noise_transfer}
RESULTS_DIR=${RESULTS_DIR:-docs/results/noise_transfer}
REPORT=${REPORT:-docs/results/noise_transfer.md}
# Every run here starts from the default of 2026-12-18 (models/default.ckpt until 2026-12-24,
# when the soup this script made replaced it); taken from git history when it is not there.
START=${START:-out/start_models/default_2026-12-18.ckpt}
if [ ! -f "$START" ] && [ "$START" = out/start_models/default_2026-12-18.ckpt ]; then
  mkdir -p out/start_models
  git show 6804b6b:models/default.ckpt > "$START.tmp" && mv "$START.tmp" "$START"
fi
W=${W:-320}
H=${H:-96}
BATCH=${BATCH:-4}
STEPS=${STEPS:-400}
LR=${LR:-5e-5}
SEEDS=${SEEDS:-"1 2"}
ARMS=${ARMS:-"control noise"}
SOUPS=${SOUPS-"noise"}  # arms whose seeds are also averaged into one model (scat-export --average)
REFIT=${REFIT:-}  # run names whose JSON predates the fitted scale: retrain and re-evaluate them
CLIP=../shared/data/kitti_raw_clip
DRIVE=2011_09_26/2011_09_26_drive_clip_sync
BIN="$BUILD_DIR/bin"
BUDGET="START=$START W=$W H=$H BATCH=$BATCH STEPS=$STEPS LR=$LR"

if [ -z "${SKIP_BUILD:-}" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)" --target scat-synth scat-train scat-eval scat-export scat-inspect
fi
[ -d "$CLIP/$DRIVE" ] || { echo "needs the real KITTI clip at $CLIP" >&2; exit 2; }
mkdir -p "$OUT/runs" "$OUT/eval" "$RESULTS_DIR"

DATA="$OUT/tinycity"
if [ ! -f "$DATA/splits/train_files.txt" ]; then
  "$BIN/scat-synth" --output "$DATA" --sequences 300 --frames 5 --width "$W" --height "$H" --seed 2026 --preset road \
    --no-stereo --test-fraction 0.1 --val-fraction 0.05
fi
# The same drives with photo materials (scat-synth --photo-textures, probability 0.5): the
# data of the noise_photo arm. PHOTOS: a folder of photographs that are not the clip
# (photo_textures.sh extracts the Udacity dashcam frames to out/photo_textures/photos).
PHOTO_DATA="$OUT/tinycity_photo"
if [[ " $ARMS " == *" noise_photo "* ]] && [ ! -f "$PHOTO_DATA/splits/train_files.txt" ]; then
  [ -d "${PHOTOS:-}" ] || { echo "the noise_photo arm needs PHOTOS=<folder of photographs>" >&2; exit 2; }
  "$BIN/scat-synth" --output "$PHOTO_DATA" --sequences 300 --frames 5 --width "$W" --height "$H" --seed 2026 --preset road \
    --no-stereo --test-fraction 0.1 --val-fraction 0.05 --photo-textures "$PHOTOS" --photo-texture-prob 0.5
fi
data_of() { if [ "$1" = noise_photo ]; then echo "$PHOTO_DATA"; else echo "$DATA"; fi; }
TEST_SPLIT="$OUT/test_subset.txt"
head -n 100 "$DATA/splits/test_files.txt" > "$TEST_SPLIT"
CLIP_SPLIT="$OUT/clip_eval.txt"
for f in $(seq 0 14); do echo "$DRIVE $f l"; done > "$CLIP_SPLIT"

look="--set augment.color_jitter_prob=0.8 --set augment.brightness=0.35 --set augment.contrast=0.35 \
--set augment.saturation=0.4 --set augment.hue=0.1 --set augment.grayscale_prob=0.2 --set augment.channel_shuffle_prob=0.3 \
--set augment.gamma=0.3 --set augment.blur_prob=0.3 --set augment.blur_sigma_max=1.0"
arm() {
  case "$1" in
    control) echo "--set augment.noise_prob=0.3 --set augment.noise_std_max=0.03" ;;
    noise) echo "--set augment.noise_prob=0.5 --set augment.noise_std_max=0.44" ;;
    # The noise arm in mixed precision (train.precision=bf16): does bfloat16 training change
    # what the recipe produces? Same seeds as the noise arm's fp32 runs.
    noise_bf16) echo "--set augment.noise_prob=0.5 --set augment.noise_std_max=0.44 --set train.precision=bf16" ;;
    # The noise arm on the same drives with photo materials (photo_textures.md): does taking
    # TinyCity's own textures away carry depth better to real frames?
    noise_photo) echo "--set augment.noise_prob=0.5 --set augment.noise_std_max=0.44" ;;
    *) echo "unknown arm $1" >&2; exit 2 ;;
  esac
}

# A run's results are complete when they hold the TinyCity-fitted metric scale (added
# 2026-12-24; older JSON lacks it and is redone for the names in REFIT).
complete() { [ -f "$RESULTS_DIR/$1.json" ] && grep -q '"clip_metric_fitted"' "$RESULTS_DIR/$1.json"; }
wanted() { complete "$1" && return 1; [ ! -f "$RESULTS_DIR/$1.json" ] || [[ " $REFIT " == *" $1 "* ]]; }

evaluate() {  # checkpoint, name
  local ck=$1 name=$2
  wanted "$name" || return 0
  {
    "$BIN/scat-eval" --model "$ck" --data "$CLIP" --split "$CLIP_SPLIT" --gt velodyne --json "$OUT/eval/$name.clip.json" \
      > "$OUT/eval/$name.clip.log" 2>&1
    "$BIN/scat-eval" --model "$ck" --data "$CLIP" --split "$CLIP_SPLIT" --gt velodyne --no-median-scaling \
      --json "$OUT/eval/$name.clip_metric.json" > "$OUT/eval/$name.clip_metric.log" 2>&1
    "$BIN/scat-eval" --model "$ck" --data "$DATA" --split "$TEST_SPLIT" --gt annotated --json "$OUT/eval/$name.tinycity.json" \
      > "$OUT/eval/$name.tinycity.log" 2>&1
    # The served scale fitted on synthetic data only: the mean per-image median ratio on
    # TinyCity's validation drives (exact depth), written into the checkpoint with
    # scat-export --depth-scale, then the real frames in metres with it.
    "$BIN/scat-eval" --model "$ck" --data "$DATA" --split "$DATA/splits/val_files.txt" --gt annotated \
      --json "$OUT/eval/$name.tinycity_val.json" > "$OUT/eval/$name.tinycity_val.log" 2>&1
    local fitted
    fitted=$(/usr/bin/python3 scripts/fitted_scale.py "$BIN" "$ck" "$OUT/eval/$name.tinycity_val.json")
    "$BIN/scat-export" --model "$ck" --output "$OUT/eval/$name.fitted.ckpt" --no-pose --depth-scale "$fitted" \
      > "$OUT/eval/$name.export.log" 2>&1
    "$BIN/scat-eval" --model "$OUT/eval/$name.fitted.ckpt" --data "$CLIP" --split "$CLIP_SPLIT" --gt velodyne \
      --no-median-scaling --json "$OUT/eval/$name.clip_metric_fitted.json" > "$OUT/eval/$name.clip_metric_fitted.log" 2>&1
    rm -f "$OUT/eval/$name.fitted.ckpt"
    /usr/bin/python3 - "$OUT/eval" "$name" "$RESULTS_DIR" "$BUDGET" "$OUT/runs/$name/log.jsonl" <<'PY'
import json, os, sys
ev, name, results, budget, log = sys.argv[1:6]
sys.path.insert(0, "scripts/experiments")
from eval_json import metrics
res = {"run": name, "budget": budget,
       "clip": metrics(os.path.join(ev, name + ".clip.json")),
       "clip_metric": metrics(os.path.join(ev, name + ".clip_metric.json")),
       "tinycity": metrics(os.path.join(ev, name + ".tinycity.json")),
       "tinycity_val": metrics(os.path.join(ev, name + ".tinycity_val.json")),
       "clip_metric_fitted": metrics(os.path.join(ev, name + ".clip_metric_fitted.json"))}
if os.path.exists(log):
    res["train_log_tail"] = [json.loads(l) for l in open(log) if l.strip()][-1:]
tmp = os.path.join(results, name + ".json.tmp")
json.dump(res, open(tmp, "w"), indent=1)
os.replace(tmp, os.path.join(results, name + ".json"))
PY
  }
}

evaluate "$START" start
for seed in $SEEDS; do
  for a in $ARMS; do
    name="${a}_s${seed}"
    wanted "$name" || continue
    run="$OUT/runs/$name"
    if [ ! -f "$run/done" ]; then
      if [ -f "$run/last.ckpt" ]; then
        "$BIN/scat-train" --resume --output "$run"
      else
        # shellcheck disable=SC2046,SC2086
        "$BIN/scat-train" --data "$(data_of "$a")" --output "$run" --set model.width="$W" --set model.height="$H" \
          --set train.batch_size="$BATCH" --set train.seed="$seed" --set train.epochs=1000 --set train.max_steps="$STEPS" \
          --set train.mode=supervised --set model.init_checkpoint="$START" --set train.learning_rate="$LR" \
          --set train.scheduler_step_epochs=100000 --set data.val_max_images=40 --set output.log_every_steps=20 \
          $look $(arm "$a")
      fi
      touch "$run/done"
    fi
    evaluate "$run/last.ckpt" "$name"
  done
done

# Uniform weight soups (scat-export --average) of each arm's seeds that have a checkpoint
# here: the seeds start from one model, so their average is one model whose error a seed's
# luck moves less (no seed is picked).
for a in $SOUPS; do
  members=()
  for seed in $SEEDS; do
    [ -f "$OUT/runs/${a}_s${seed}/last.ckpt" ] && members+=("$OUT/runs/${a}_s${seed}/last.ckpt")
  done
  [ "${#members[@]}" -ge 2 ] || continue
  name="soup_${a}_$(echo $SEEDS | tr ' ' '-')"  # e.g. soup_noise_1-2-3-4: one soup per seed set
  complete "$name" && continue
  args=()
  for m in "${members[@]:1}"; do args+=(--average "$m"); done
  "$BIN/scat-export" --model "${members[0]}" "${args[@]}" --no-pose --output "$OUT/eval/$name.ckpt" > "$OUT/eval/$name.export.log" 2>&1
  evaluate "$OUT/eval/$name.ckpt" "$name"
  /usr/bin/python3 - "$RESULTS_DIR/$name.json" "${members[@]}" <<'PY'
import json, os, sys
path, members = sys.argv[1], sys.argv[2:]
r = json.load(open(path))
r["soup_of"] = members
tmp = path + ".tmp"
json.dump(r, open(tmp, "w"), indent=1)
os.replace(tmp, path)
PY
done

/usr/bin/python3 - "$RESULTS_DIR" "$REPORT" "$BUDGET" "$ARMS" <<'PY'
import glob, json, math, os, sys
results, report, budget, arms = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4].split()
runs = {os.path.basename(p)[:-len(".json")]: json.load(open(p)) for p in sorted(glob.glob(os.path.join(results, "*.json")))}
cols = [("clip abs_rel ↓", lambda r: r["clip"]["abs_rel"]), ("clip δ<1.25 ↑", lambda r: r["clip"]["a1"]),
        ("clip abs_rel, gt < 15 m ↓", lambda r: r["clip"]["near"]["abs_rel"]),
        ("clip δ<1.25, gt < 15 m ↑", lambda r: r["clip"]["near"]["a1"]),
        ("clip abs_rel in metres ↓", lambda r: r["clip_metric"]["abs_rel"]),
        ("scale (median gt / median pred)", lambda r: r["clip"]["scale"]["mean"]),
        ("clip abs_rel in metres, scale fitted on TinyCity val ↓", lambda r: r["clip_metric_fitted"]["abs_rel"]),
        ("TinyCity val scale", lambda r: r["tinycity_val"]["scale"]["mean"]),
        ("TinyCity road test abs_rel ↓", lambda r: r["tinycity"]["abs_rel"])]
def cell(vals):
    if not vals:
        return "–"
    m = sum(vals) / len(vals)
    if len(vals) == 1:
        return f"{m:.3f}"
    sd = math.sqrt(sum((v - m) ** 2 for v in vals) / (len(vals) - 1))
    return f"{m:.3f} ± {sd:.3f} ({', '.join(f'{v:.3f}' for v in vals)})"
lines = ["# Strong input noise and the sim-to-real gap: the default of 2026-12-18, fine-tuned with and without it", "",
         "Written by `scripts/experiments/noise_transfer.sh` (do not edit by hand). "
         f"Budget: `{budget}`. Real KITTI clip frames 0–14 (Velodyne, never trained on), median-scaled unless "
         "said; TinyCity road test: 100 images of its test drives. Mean ± sample sd over seeds (each seed in brackets).", "",
         "| run | seeds | " + " | ".join(c[0] for c in cols) + " |", "|---|---|" + "---|" * len(cols)]
# Every arm that has runs, whichever ARMS this invocation ran.
arms = [a for a in ["control", "noise", "noise_bf16", "noise_photo"] + arms
        if any(k.startswith(a + "_s") for k in runs)]
arms = list(dict.fromkeys(arms))
groups = [("start (the default of 2026-12-18)", ["start"])] + [(a, sorted(k for k in runs if k.startswith(a + "_s"))) for a in arms]
groups += [(f"uniform weight soup of {a} seeds {k[len('soup_' + a) + 1:].replace('-', ', ')}", [k])
           for a in arms for k in sorted(runs)
           if k.startswith("soup_" + a + "_") and k[len("soup_" + a) + 1:].replace("-", "").isdigit()]
for label, names in groups:
    rs = [runs[n] for n in names if n in runs]
    if not rs:
        continue
    def values(f):
        out = []
        for r in rs:
            try:
                out.append(f(r))
            except KeyError:  # runs from before a column existed
                pass
        return out
    lines.append(f"| {label} | {len(rs)} | " + " | ".join(cell(values(f)) for _, f in cols) + " |")
notes = os.path.splitext(report)[0] + "_notes.md"
if os.path.exists(notes):
    lines += ["", open(notes).read()]
tmp = report + ".tmp"
open(tmp, "w").write("\n".join(lines) + "\n")
os.replace(tmp, report)
print("\n".join(lines))
PY
