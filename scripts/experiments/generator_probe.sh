#!/usr/bin/env bash
# Is SCAT's generator adversarial at all? (issue "Evidence that SCAT hardens a model", §3)
#
# Short adversarial runs from one shared start (TinyCity, a supervised depth pre-training and
# a pose network pre-trained on the exact poses), each logging every PROBE steps the
# adversarial loss under the generator's δ against white noise of the same norm
# (scat.random_probe_every_steps: adv_over_random > 1 means harder than chance), plus the
# clean/adversarial gradient cosine. Sweeps, one variable at a time around the defaults:
#   generator learning rate 1e-4 (the paper's), 1e-3, 1e-2
#   ε at 640x192: 20, 60, 135 (default), 180 (scaled to the training size by the trainer)
#   κ (mode scat's SDN skip scale): 0.3, 0.5, 0.7 (default), 1.0
#   generator: the image-conditioned one (scat.generator=image) at 1e-4 and 1e-3, against
#   the noise-only default (the lr sweep)
# Resumable: a finished run has <run>/done and its summary <OUT>/summary/<name>.json; a killed
# run continues from its last.ckpt; the report is written from whatever summaries exist
# (missing rows are marked):
#
#   scripts/experiments/generator_probe.sh                  # every sweep
#   SWEEPS="lr" STEPS=300 scripts/experiments/generator_probe.sh
set -euo pipefail
cd "$(dirname "$0")/../.."

BUILD_DIR=${BUILD_DIR:-build}
OUT=${OUT:-out/generator_probe}
W=${W:-128}
H=${H:-64}
STEPS=${STEPS:-200}
PROBE=${PROBE:-10}
BATCH=${BATCH:-4}
SEED=${SEED:-1}
MODE=${MODE:-scat}
PRETRAIN_STEPS=${PRETRAIN_STEPS:-300}
SWEEPS=${SWEEPS:-"lr gen eps kappa"}
RESULTS=${RESULTS:-docs/results/generator_probe.md}
BIN="$BUILD_DIR/bin"

if [ -z "${SKIP_BUILD:-}" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)" --target scat-synth scat-train
fi
mkdir -p "$OUT/summary" "$(dirname "$RESULTS")"

# DATA and PRETRAIN_CKPT may name another experiment's TinyCity and start (e.g. pose_start.sh's
# pretrain_depth_pose, made with the same settings) instead of making them again.
DATA=${DATA:-$OUT/tinycity}
if [ ! -f "$DATA/splits/train_files.txt" ]; then
  "$BIN/scat-synth" --output "$DATA" --sequences 40 --frames 12 --width "$W" --height "$H" --seed 2026 --no-stereo \
    --min-speed 0.5
fi
common="--data $DATA --set model.width=$W --set model.height=$H --set train.batch_size=$BATCH --set train.seed=$SEED \
--set train.epochs=1000 --set data.val_split=none --set output.log_every_steps=$PROBE \
--set model.pose_translation_gain=100"

# The shared start: supervised depth and exact-pose pre-training together.
pre="$OUT/runs/pretrain"
if [ -n "${PRETRAIN_CKPT:-}" ]; then
  mkdir -p "$pre"
  ln -sfn "$(realpath "$PRETRAIN_CKPT")" "$pre/last.ckpt"
  echo "linked $PRETRAIN_CKPT" > "$pre/done"
fi
if [ ! -f "$pre/done" ]; then
  if [ -f "$pre/last.ckpt" ]; then
    "$BIN/scat-train" --resume --output "$pre"
  else
    "$BIN/scat-train" $common --output "$pre" --set train.mode=supervised --set loss.pose_weight=1 \
      --set train.max_steps="$PRETRAIN_STEPS" --set output.checkpoint_every_steps=100
  fi
  echo ok > "$pre/done"
fi

run_one() {  # name, overrides...
  local name=$1; shift
  local run="$OUT/runs/$name"
  if [ ! -f "$run/done" ]; then
    if [ -f "$run/last.ckpt" ]; then
      "$BIN/scat-train" --resume --output "$run"
    else
      # shellcheck disable=SC2086
      "$BIN/scat-train" $common --output "$run" --set model.init_checkpoint="$pre/last.ckpt" --set train.mode="$MODE" \
        --set train.max_steps="$STEPS" --set scat.random_probe_every_steps="$PROBE" --set output.checkpoint_every_steps=50 \
        --set scat.ramp_steps=$((STEPS / 4)) --set scat.buffer_push_every_steps=$((STEPS / 10)) "$@"
    fi
    echo ok > "$run/done"
  fi
  /usr/bin/python3 - "$run/log.jsonl" "$OUT/summary/$name.json" "$name" "$*" <<'PY'
import json, sys, os
log, out, name, overrides = sys.argv[1:5]
rows = [json.loads(l) for l in open(log) if l.strip()]
probe = [r for r in rows if "adv_over_random" in r]
cos = [r["grad_cos"] for r in rows if "grad_cos" in r]
n = len(probe)
quarter = lambda xs, q: xs[q * len(xs) // 4:(q + 1) * len(xs) // 4]
mean = lambda xs: sum(xs) / len(xs) if xs else float("nan")
ratios = [r["adv_over_random"] for r in probe]
summary = {
    "name": name, "overrides": overrides, "steps": rows[-1]["step"] if rows else 0,
    "probes": n,
    "adv_over_random_by_quarter": [mean(quarter(ratios, q)) for q in range(4)],
    "adv_over_random_last": ratios[-1] if ratios else None,
    "share_probes_harder_than_random": mean([1.0 if x > 1 else 0.0 for x in ratios]),
    "grad_cos_mean": mean(cos), "grad_cos_share_negative": mean([1.0 if c < 0 else 0.0 for c in cos]),
    "loss_clean_last_quarter": mean([r["loss_clean"] for r in quarter([r for r in rows if "loss_clean" in r], 3)]),
    "images_per_s": mean([r["images_per_s"] for r in rows if "images_per_s" in r]),
}
tmp = out + ".tmp"
json.dump(summary, open(tmp, "w"), indent=2)
os.replace(tmp, out)
PY
}

for sweep in $SWEEPS; do
  case "$sweep" in
    lr) for v in 1e-4 1e-3 1e-2; do run_one "lr_$v" --set scat.generator_lr="$v"; done ;;
    eps) for v in 20 60 135 180; do run_one "eps_$v" --set scat.epsilon="$v"; done ;;
    kappa) for v in 0.3 0.5 0.7 1.0; do run_one "kappa_$v" --set scat.kappa="$v"; done ;;
    gen) for v in 1e-4 1e-3; do run_one "image_lr_$v" --set scat.generator=image --set scat.generator_lr="$v"; done ;;
    *) echo "unknown sweep $sweep (lr, eps, kappa, gen)" >&2; exit 2 ;;
  esac
done

/usr/bin/python3 - "$OUT/summary" "$RESULTS" "W=$W H=$H STEPS=$STEPS PROBE=$PROBE BATCH=$BATCH SEED=$SEED MODE=$MODE PRETRAIN_STEPS=$PRETRAIN_STEPS" <<'PY'
import json, os, sys
d, results, budget = sys.argv[1:4]
expected = [f"lr_{v}" for v in ("1e-4", "1e-3", "1e-2")] + [f"image_lr_{v}" for v in ("1e-4", "1e-3")] + \
           [f"eps_{v}" for v in (20, 60, 135, 180)] + \
           [f"kappa_{v}" for v in ("0.3", "0.5", "0.7", "1.0")]
lines = ["# Is the generator adversarial? L_adv under the generator's δ against white noise of the same norm", "",
         "Written by `scripts/experiments/generator_probe.sh` from `" + d + "/*.json` (do not edit by hand).", "",
         f"Budget: `{budget}`. Every run starts from the same supervised depth + exact-pose pre-training on TinyCity; "
         "the ratio is L_adv(generator δ) / L_adv(random δ, same ε), measured every PROBE steps at the same weights "
         "(> 1: the generator finds harder noise than chance).", "",
         "| run | steps | ratio, 1st quarter | 2nd | 3rd | 4th | probes > 1 | grad cos mean | cos < 0 | clean loss (last quarter) | images/s |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
f = lambda x: "–" if x is None or x != x else f"{x:.4f}"
for name in expected:
    p = os.path.join(d, name + ".json")
    if not os.path.exists(p):
        lines.append(f"| {name} | not run | | | | | | | | | |")
        continue
    s = json.load(open(p))
    q = s["adv_over_random_by_quarter"]
    lines.append(f"| {name} | {s['steps']} | {f(q[0])} | {f(q[1])} | {f(q[2])} | {f(q[3])} | "
                 f"{100 * s['share_probes_harder_than_random']:.0f} % | {f(s['grad_cos_mean'])} | "
                 f"{100 * s['grad_cos_share_negative']:.1f} % | {f(s['loss_clean_last_quarter'])} | {s['images_per_s']:.2f} |")
tmp = results + ".tmp"
open(tmp, "w").write("\n".join(lines) + "\n")
os.replace(tmp, results)
print("wrote", results)
PY
