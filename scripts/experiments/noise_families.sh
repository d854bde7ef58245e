#!/usr/bin/env bash
# How hard can noise of norm ε make the adversarial loss at all, and which noise does it?
# (issue "Evidence that SCAT hardens a model", §3: why the generator is no harder than chance)
#
# Short adversarial runs from one trained start (TinyCity, supervised depth + exact-pose
# pre-training, the generator_probe start), every PROBE steps measuring L_adv at the same
# weights under the reference families of trainer/adversarial/probe_noise.h, all projected to
# the same ε: white (the reference), grey, shift (inside the 1x1 generator's reach), low8,
# low32 (spatially correlated: outside it), gradient (first-order steepest ascent: an upper
# reference). Logged ratios: adv_over_random (the generator), probe_<family>_over_random,
# random_over_clean (does noise of this norm hurt at all).
# Runs: the paper's ε (135 at 640x192) and 4x that, mode scat with the defaults.
# Resumable (a finished run has <run>/done and <OUT>/summary/<name>.json); the report
# (docs/results/noise_families.md) is written from whatever summaries exist:
#
#   scripts/experiments/noise_families.sh
#   EPSILONS="135" STEPS=200 scripts/experiments/noise_families.sh
set -euo pipefail
cd "$(dirname "$0")/../.."

BUILD_DIR=${BUILD_DIR:-build}
OUT=${OUT:-out/noise_families}
W=${W:-128}
H=${H:-64}
STEPS=${STEPS:-100}
PROBE=${PROBE:-5}
BATCH=${BATCH:-4}
SEED=${SEED:-1}
MODE=${MODE:-scat}
EPSILONS=${EPSILONS:-"135 540"}
DATA=${DATA:-out/pose_start/tinycity}
PRETRAIN_CKPT=${PRETRAIN_CKPT:-out/pose_start/runs/pretrain_depth_pose/last.ckpt}
RESULTS=${RESULTS:-docs/results/noise_families.md}
FAMILIES="grey,shift,low8,low32,gradient"
BIN="$BUILD_DIR/bin"

if [ -z "${SKIP_BUILD:-}" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)" --target scat-train
fi
[ -f "$DATA/splits/train_files.txt" ] || { echo "no TinyCity at $DATA (run scripts/experiments/pose_start.sh, or set DATA)" >&2; exit 2; }
[ -f "$PRETRAIN_CKPT" ] || { echo "no start checkpoint $PRETRAIN_CKPT (set PRETRAIN_CKPT)" >&2; exit 2; }
mkdir -p "$OUT/summary" "$(dirname "$RESULTS")"

run_one() {  # name, overrides...
  local name=$1; shift
  local run="$OUT/runs/$name"
  if [ ! -f "$run/done" ]; then
    if [ -f "$run/last.ckpt" ]; then
      "$BIN/scat-train" --resume --output "$run"
    else
      # shellcheck disable=SC2086
      "$BIN/scat-train" --data "$DATA" --output "$run" --set model.width="$W" --set model.height="$H" \
        --set train.batch_size="$BATCH" --set train.seed="$SEED" --set train.epochs=1000 --set data.val_split=none \
        --set output.log_every_steps="$PROBE" --set model.pose_translation_gain=100 \
        --set model.init_checkpoint="$PRETRAIN_CKPT" --set train.mode="$MODE" --set train.max_steps="$STEPS" \
        --set scat.random_probe_every_steps="$PROBE" --set scat.probe_noise="$FAMILIES" --set scat.probe_depth_error=true \
        --set output.checkpoint_every_steps=25 --set scat.ramp_steps=$((STEPS / 4)) \
        --set scat.buffer_push_every_steps=$((STEPS / 10)) "$@"
    fi
    echo ok > "$run/done"
  fi
  /usr/bin/python3 - "$run/log.jsonl" "$OUT/summary/$name.json" "$name" "$*" <<'PY'
import json, math, os, sys
log, out, name, overrides = sys.argv[1:5]
rows = [json.loads(l) for l in open(log) if l.strip()]
probe = [r for r in rows if "adv_over_random" in r]
def stat(xs):
    if not xs: return None
    m = sum(xs) / len(xs)
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else 0.0
    return {"mean": m, "sd": sd, "min": min(xs), "max": max(xs), "n": len(xs)}
keys = ["adv_over_random", "random_over_clean"] + [k for k in (probe[0].keys() if probe else [])
                                                   if k.startswith("probe_") and k.endswith(("_over_random", "_abs_rel"))]
keys += ["probe_clean_photometric", "probe_white_photometric", "probe_identity_ceiling"]
for r in probe:  # how far the clean photometric term is from its auto-masking ceiling
    if "probe_identity_ceiling" in r: r["ceiling_over_clean"] = r["probe_identity_ceiling"] / r["probe_clean_photometric"]
keys.append("ceiling_over_clean")
summary = {"name": name, "overrides": overrides, "steps": rows[-1]["step"] if rows else 0, "probes": len(probe),
           "ratios": {k: stat([r[k] for r in probe if k in r]) for k in keys},
           "ratios_second_half": {k: stat([r[k] for r in probe[len(probe) // 2:] if k in r]) for k in keys}}
tmp = out + ".tmp"
json.dump(summary, open(tmp, "w"), indent=2)
os.replace(tmp, out)
PY
}

for eps in $EPSILONS; do run_one "eps_$eps" --set scat.epsilon="$eps"; done

/usr/bin/python3 - "$OUT/summary" "$RESULTS" "W=$W H=$H STEPS=$STEPS PROBE=$PROBE BATCH=$BATCH SEED=$SEED MODE=$MODE start=$PRETRAIN_CKPT" <<'PY'
import json, os, sys
d, results, budget = sys.argv[1:4]
cols = [("random_over_clean", "white / clean"), ("adv_over_random", "generator"), ("probe_grey_over_random", "grey"),
        ("probe_shift_over_random", "shift"), ("probe_low8_over_random", "low8"), ("probe_low32_over_random", "low32"),
        ("probe_gradient_over_random", "gradient")]
lines = ["# Which noise of norm ε hurts the adversarial loss? Reference families against white noise", "",
         "Written by `scripts/experiments/noise_families.sh` from `" + d + "/*.json` (do not edit by hand).", "",
         f"Budget: `{budget}`. Each cell: L_adv under that family's δ / L_adv under white noise of the same norm, "
         "at the same weights and batch (mean ± sd over the probes, min–max below); the first column is "
         "L_adv(white) / L_clean. Families: probe_noise.h.", "",
         "| run | probes | " + " | ".join(c[1] for c in cols) + " |", "|---|---|" + "---|" * len(cols)]
runs = [json.load(open(os.path.join(d, n))) for n in sorted(os.listdir(d)) if n.endswith(".json")]
def cell(s, key, fmt):
    r = s["ratios"].get(key)
    return "–" if not r else fmt(r)
wide = lambda r: f"{r['mean']:.4f} ± {r['sd']:.4f}<br>{r['min']:.3f}–{r['max']:.3f}"
short = lambda r: f"{r['mean']:.3f} ± {r['sd']:.3f}"
for s in runs:
    lines.append(f"| {s['name']} ({s['steps']} steps) | {s['probes']} | " + " | ".join(cell(s, k, wide) for k, _ in cols) + " |")
depth = ["clean", "generator", "white", "grey", "shift", "low8", "low32", "gradient"]
lines += ["", "Depth error under the same δ (scat.probe_depth_error): median-scaled abs_rel of the batch's depth "
          "against TinyCity's exact depth (mean ± sd over the probes). The photometric loss and the depth error "
          "need not move together: compare each column's rise over `clean` with the loss ratios above.", "",
          "| run | " + " | ".join(depth) + " |", "|---|" + "---|" * len(depth)]
for s in runs:
    lines.append(f"| {s['name']} | " + " | ".join(cell(s, f"probe_{k}_abs_rel", short) for k in depth) + " |")
photo = [("probe_clean_photometric", "clean"), ("probe_white_photometric", "white"),
         ("probe_identity_ceiling", "ceiling"), ("ceiling_over_clean", "ceiling / clean")]
lines += ["", "The photometric term (mean over scales of the per-pixel minimum) clean and under white noise, and its "
          "ceiling with auto-masking (the identity errors' minimum, which no δ can push the minimum above).", "",
          "| run | " + " | ".join(c[1] for c in photo) + " |", "|---|" + "---|" * len(photo)]
for s in runs:
    lines.append(f"| {s['name']} | " + " | ".join(cell(s, k, short) for k, _ in photo) + " |")
tmp = results + ".tmp"
open(tmp, "w").write("\n".join(lines) + "\n")
os.replace(tmp, results)
print("wrote", results)
PY
