#!/usr/bin/python3
"""Writes docs/results/table1.md from the run JSON files of table1_converged.sh.

Every row is a mean ± sample standard deviation over the seeds that exist, with every seed's
value. A difference from the baseline is called separable only when it is larger than the sum
of the two rows' seed spreads (|Δ| > sd_model + sd_baseline); a one-seed row borrows the
baseline's spread for itself. mCE is given twice: against our own baseline (CE_c =
DEE_c(model) / mean over the baseline's seeds of DEE_c(baseline)) and against RoboDepth's
MonoDepth2 R18 table (what scat-eval reports).
"""
import argparse
import glob
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from table1_report import LABELS, PAPER  # noqa: E402

MODELS = ["baseline", "noise", "da", "ada", "scat", "cgs_only", "sdn_only"]
LABELS = dict(LABELS, noise="+ white-noise aug. (p 0.5, σ ≤ 0.44)")
GROUPS = {
    "noise": ["gaussian_noise", "shot_noise", "impulse_noise", "iso_noise"],
    "blur": ["defocus_blur", "glass_blur", "motion_blur", "zoom_blur"],
    "weather": ["snow", "frost", "fog"],
    "digital": ["brightness", "dark", "contrast", "elastic_transform", "pixelate", "jpeg_compression", "color_quant"],
}


def mean_sd(values):
    n = len(values)
    if n == 0:
        return float("nan"), float("nan")
    m = sum(values) / n
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1)) if n > 1 else float("nan")
    return m, sd


def fmt(values, digits=3):
    m, sd = mean_sd(values)
    if not values:
        return "–"
    each = ", ".join(f"{v:.{digits}f}" for v in values)
    if len(values) == 1:
        return f"{m:.{digits}f} (1 seed)"
    return f"{m:.{digits}f} ± {sd:.{digits}f} ({each})"


def verdict(model_values, base_values, lower_is_better=True):
    """'better' / 'worse' when separable, else 'not separable'; with the numbers."""
    if not model_values or not base_values:
        return "–"
    m, sm = mean_sd(model_values)
    b, sb = mean_sd(base_values)
    if math.isnan(sb):
        return f"{m - b:+.3f} (baseline has 1 seed: spread unknown)"
    if math.isnan(sm):
        sm = sb
    d = m - b
    if abs(d) <= sm + sb:
        return f"{d:+.3f}, not separable (spread {sm + sb:.3f})"
    good = d < 0 if lower_is_better else d > 0
    return f"{d:+.3f}, **{'better' if good else 'worse'}** (spread {sm + sb:.3f})"


def suite_abs_rel(report, names=None):
    cases = [c for c in report["robustness"]["cases"] if names is None or c["corruption"] in names]
    return sum(c["abs_rel"] for c in cases) / len(cases)


def mce_against(report, base_dee):
    ces = [c["dee"] / base_dee[c["corruption"]] for c in report["robustness"]["corruptions"]
           if base_dee.get(c["corruption"])]
    return 100.0 * sum(ces) / len(ces) if ces else float("nan")


def collect(runs, model, dataset, fn):
    out = []
    for r in runs.get(model, []):
        rep = r.get(dataset)
        if rep is None:
            continue
        v = fn(rep)
        if v is not None:
            out.append(v)
    return out


def robust(fn):
    return lambda rep: fn(rep) if "robustness" in rep else None


def dataset_table(runs, dataset, title):
    base_reports = [r[dataset] for r in runs.get("baseline", []) if r.get(dataset) and "robustness" in r[dataset]]
    if not base_reports:
        return f"## {title}\n\nNo baseline run evaluated yet.\n"
    base_dee = {}
    for rep in base_reports:
        for c in rep["robustness"]["corruptions"]:
            base_dee.setdefault(c["corruption"], []).append(c["dee"])
    base_dee = {k: sum(v) / len(v) for k, v in base_dee.items()}
    cols = [
        ("clean abs_rel ↓", lambda rep: rep["abs_rel"], True),
        ("clean δ<1.25 ↑", lambda rep: rep["a1"], False),
        ("corrupted abs_rel ↓ (18 x 5)", robust(suite_abs_rel), True),
        ("mCE ↓ (our baseline = 100)", robust(lambda rep: mce_against(rep, base_dee)), True),
        ("mCE ↓ (RoboDepth MonoDepth2)", robust(lambda rep: rep["robustness"]["mce"]), True),
        ("mRR ↑", robust(lambda rep: rep["robustness"]["mrr"]), False),
    ]
    if dataset == "clip":  # the range where obstacles are (issue "Depth that sees the truck next to you")
        cols[2:2] = [("clean abs_rel, gt < 15 m ↓", lambda rep: rep["near"]["abs_rel"] if "near" in rep else None, True),
                     ("clean δ<1.25, gt < 15 m ↑", lambda rep: rep["near"]["a1"] if "near" in rep else None, False)]
    lines = [f"## {title}", "", "Mean ± sample standard deviation over seeds (every seed's value in brackets).", "",
             "| model | seeds | " + " | ".join(c[0] for c in cols) + " |", "|---|---|" + "---|" * len(cols)]
    present = [m for m in MODELS if runs.get(m)]
    for m in present:
        seeds = ", ".join(str(r["seed"]) for r in runs[m])
        digits = lambda name: 2 if "mCE" in name or "mRR" in name else 3  # noqa: E731
        lines.append(f"| {LABELS.get(m, m)} | {seeds} | " +
                     " | ".join(fmt(collect(runs, m, dataset, f), digits(n)) for n, f, _ in cols) + " |")
    lines += ["", "Difference from the baseline (model mean − baseline mean):", "",
              "| model | " + " | ".join(c[0] for c in cols) + " |", "|---|" + "---|" * len(cols)]
    for m in present:
        if m == "baseline":
            continue
        lines.append(f"| {LABELS.get(m, m)} | " + " | ".join(
            verdict(collect(runs, m, dataset, f), collect(runs, "baseline", dataset, f), low) for _, f, low in cols) + " |")
    lines += ["", "Corrupted abs_rel by group (mean over its corruptions x 5 severities):", "",
              "| model | " + " | ".join(GROUPS) + " |", "|---|" + "---|" * len(GROUPS)]
    for m in present:
        cells = []
        for names in GROUPS.values():
            f = robust(lambda rep, names=names: suite_abs_rel(rep, names))
            v = collect(runs, m, dataset, f)
            cell = fmt(v)
            if m != "baseline":
                cell += "; " + verdict(v, collect(runs, "baseline", dataset, f))
            cells.append(cell)
        lines.append(f"| {LABELS.get(m, m)} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def sweep(runs, prefix, default_value, title, extra=None):
    """One setting of mode scat varied (the paper's Tables 3-4 shape); `scat` is the default point,
    `extra` {value: model} adds rows that are the same setting under another name."""
    points = {}
    for m, rs in runs.items():
        if m.startswith(prefix):
            points[float(m[len(prefix):])] = m
    if not points:
        return f"{title}: not run.\n"
    if runs.get("scat"):
        points.setdefault(default_value, "scat")
    for v, m in (extra or {}).items():
        if runs.get(m):
            points.setdefault(v, m)
    base_dee = {}
    for r in runs.get("baseline", []):
        for c in r["tinycity"]["robustness"]["corruptions"]:
            base_dee.setdefault(c["corruption"], []).append(c["dee"])
    base_dee = {k: sum(v) / len(v) for k, v in base_dee.items()}
    cols = [("TinyCity clean abs_rel ↓", "tinycity", lambda rep: rep["abs_rel"]),
            ("TinyCity corrupted abs_rel ↓", "tinycity", robust(suite_abs_rel)),
            ("TinyCity mCE ↓ (our baseline = 100)", "tinycity", robust(lambda rep: mce_against(rep, base_dee))),
            ("clip abs_rel ↓", "clip", lambda rep: rep["abs_rel"]),
            ("clip abs_rel, gt < 15 m ↓", "clip", lambda rep: rep["near"]["abs_rel"] if "near" in rep else None)]
    lines = [f"{title}:", "", "| value | run | " + " | ".join(c[0] for c in cols) + " | mean cos |",
             "|---|---|" + "---|" * len(cols) + "---|"]
    for v in sorted(points):
        m = points[v]
        cos = [r["grad_cos"]["mean"] for r in runs[m] if r.get("grad_cos")]
        lines.append(f"| {v:g}{' (default)' if v == default_value else ''} | {m} | " +
                     " | ".join(fmt(collect(runs, m, d, f)) for _, d, f in cols) + f" | {fmt(cos)} |")
    return "\n".join(lines) + "\n"


def curve_text(curve):
    return ", ".join(f"{s}: {v:.3f}" for s, v, _ in curve)


def last_quarter(curve):
    end = curve[-1][0]
    start = next(v for s, v, _ in curve if s >= 0.75 * end)
    return (curve[-1][1] - start) / start


def curves(base, runs):
    lines = ["| run | validation abs_rel (step: value) | change over the last quarter |", "|---|---|---|"]
    if base and base.get("val_curve"):
        c = base["val_curve"]
        q = last_quarter(c)
        lines.append(f"| base (the common start) | {curve_text(c)} | {100 * q:+.1f} %"
                     f"{' (plateau: under 2 %)' if abs(q) < 0.02 else ''} |")
    for m in MODELS + sorted(set(runs) - set(MODELS)):
        for r in runs.get(m, []):
            c = r.get("val_curve") or []
            if c:
                lines.append(f"| {r['run']} | {curve_text(c)} | {100 * last_quarter(c):+.1f} % |")
    return "\n".join(lines) + "\n"


def cosines(runs):
    lines = ["| run | steps | mean cos(g_clean, g_adv) | share negative |", "|---|---|---|---|"]
    for m in MODELS + sorted(set(runs) - set(MODELS)):
        for r in runs.get(m, []):
            h = r.get("grad_cos")
            if h:
                lines.append(f"| {r['run']} | {h['total']} | {h['mean']:.3f} | {100 * h['fraction_negative']:.1f} % |")
    return "\n".join(lines) + "\n"


def costs(runs):
    base_ips = [r["images_per_s"] for r in runs.get("baseline", []) if r.get("images_per_s")]
    b = sum(base_ips) / len(base_ips) if base_ips else None
    lines = ["| model | runs | wall time per run | images/s (median of the log) | step cost vs baseline |",
             "|---|---|---|---|---|"]
    for m in MODELS:
        rs = runs.get(m, [])
        if not rs:
            continue
        ips = [r["images_per_s"] for r in rs if r.get("images_per_s")]
        i = sum(ips) / len(ips) if ips else None
        wall = sum(r["wall_s"] for r in rs) / len(rs)
        lines.append(f"| {LABELS.get(m, m)} | {len(rs)} | {wall / 60:.1f} min | {i:.2f} | "
                     f"{(b / i) if (b and i) else float('nan'):.2f}x |")
    return "\n".join(lines) + "\n"


def claims(runs):
    def tc(model, f):
        return collect(runs, model, "tinycity", f)
    clean = lambda rep: rep["abs_rel"]  # noqa: E731
    corrupted = robust(suite_abs_rel)
    noise = robust(lambda rep: suite_abs_rel(rep, GROUPS["noise"]))
    out = []
    if runs.get("ada") and runs.get("baseline"):
        out.append(f"- *ADA costs clean accuracy*: clean abs_rel {verdict(tc('ada', clean), tc('baseline', clean))}.")
    if runs.get("scat") and runs.get("baseline"):
        out.append(f"- *SCAT lowers the corrupted error at about the baseline's clean error*: corrupted abs_rel "
                   f"{verdict(tc('scat', corrupted), tc('baseline', corrupted))}; noise group "
                   f"{verdict(tc('scat', noise), tc('baseline', noise))}; clean abs_rel "
                   f"{verdict(tc('scat', clean), tc('baseline', clean))}.")
    if runs.get("scat") and runs.get("ada"):
        out.append(f"- *SCAT over ADA*: corrupted abs_rel {verdict(tc('scat', corrupted), tc('ada', corrupted))}; "
                   f"clean abs_rel {verdict(tc('scat', clean), tc('ada', clean))} (ADA's spread as the reference).")

    def cos(model):
        return [r["grad_cos"]["mean"] for r in runs.get(model, []) if r.get("grad_cos")]
    if cos("cgs_only") and cos("ada"):
        out.append(f"- *CGS moves the gradient cosine up*: mean cosine, CGS only against ADA: "
                   f"{verdict(cos('cgs_only'), cos('ada'), lower_is_better=False)}.")
    if runs.get("sdn_only") and runs.get("ada"):
        out.append(f"- *SDN helps*: corrupted abs_rel, SDN only against ADA: "
                   f"{verdict(tc('sdn_only', corrupted), tc('ada', corrupted))}.")
    return "\n".join(out) + "\n" if out else "No pair of rows to compare yet.\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--results-dir", required=True)
    ap.add_argument("--output", required=True)
    ap.add_argument("--budget", required=True)
    a = ap.parse_args()
    runs, base = {}, None
    for p in sorted(glob.glob(os.path.join(a.results_dir, "*.json"))):
        with open(p) as f:
            r = json.load(f)
        if r["run"] == "base":
            base = r
            continue
        runs.setdefault(r["model"], []).append(r)
    for rs in runs.values():
        rs.sort(key=lambda r: r["seed"])
    done = [r["run"] for m in MODELS for r in runs.get(m, [])]
    doc = ["# Table 1: SCAT against a converged baseline, over seeds", "",
           "Written by `scripts/experiments/table1_converged.sh` (do not edit by hand; rerun it, or "
           "`REPORT_ONLY=1` to rewrite this page from the JSON files in "
           f"[{os.path.basename(a.results_dir)}/]({os.path.basename(a.results_dir)}/)). The earlier short, one-seed "
           "runs are in [table1_short.md](table1_short.md).", "",
           f"Budget: `{a.budget}`.", "",
           "Setup: TinyCity at 128x64 (28 training drives of 12 frames, 70 steps per epoch at batch 4). "
           "`pretrain`: supervised depth + exact poses. `base`: the self-supervised baseline from "
           "`pretrain`, trained to its plateau (seed 1). Every row then continues from `base` with the "
           "same data, steps and learning-rate schedule and its own seed (`train.seed`: batch order, "
           "augmentation, generator); the baseline row is the control that only keeps training. "
           "Evaluation of each run's `last.ckpt`: every frame of unseen TinyCity drives (a second "
           "dataset rendered with another seed; exact depth) and the real KITTI clip frames with "
           "LiDAR, each clean and under all 18 corruptions x 5 severities, median scaling.", "",
           f"Runs done: {', '.join(done) if done else 'none'}.", ""]
    notes = os.path.splitext(a.output)[0] + "_notes.md"  # hand-written reading, kept across rewrites
    if os.path.exists(notes):
        with open(notes) as f:
            doc += [f.read()]
    test_images = next((r["tinycity"].get("num_images") for m in MODELS for r in runs.get(m, []) if r.get("tinycity")), None)
    clip_images = next((r["clip"].get("num_images") for m in MODELS for r in runs.get(m, []) if r.get("clip")), None)
    doc += ["## Learning curves (TinyCity validation drives)", "", curves(base, runs),
            "## The start point (`base`) before any continuation", "",
            (f"TinyCity test abs_rel {base['tinycity']['abs_rel']:.3f}, δ<1.25 {base['tinycity']['a1']:.3f}; "
             f"KITTI clip abs_rel {base['clip']['abs_rel']:.3f}, δ<1.25 {base['clip']['a1']:.3f}.\n"
             if base and base.get("tinycity") and base.get("clip") else "Not evaluated.\n"),
            dataset_table(runs, "tinycity", f"TinyCity, unseen drives ({test_images} images), clean and 18 x 5 corruptions"),
            dataset_table(runs, "clip", f"Real KITTI clip ({clip_images} frames, Velodyne), clean and 18 x 5 corruptions"),
            "## The paper's claims at this budget (TinyCity)", "", claims(runs),
            "## Sweeps (mode scat, one setting changed)", "",
            sweep(runs, "scat_eps", 135.0, "ε at 640x192 (the paper's Table 3; scaled to 128x64 by the trainer)"),
            sweep(runs, "scat_kappa", 0.7, "κ, the skip-connection scale of SDN (the paper's Table 4; κ = 1 is "
                  "\"CGS only\")", extra={1.0: "cgs_only"}),
            sweep(runs, "scat_glr", 1e-4, "the generator's Adam learning rate (scat.generator_lr; how fast the adversary "
                  "adapts)"),
            "## Gradient cosine per run", "", cosines(runs),
            "## Training cost", "", costs(runs),
            "## The paper's numbers (MonoDepth2 R18, 640x192, KITTI; for shape only)", "", PAPER, ""]
    tmp = a.output + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(doc))
    os.replace(tmp, a.output)


if __name__ == "__main__":
    main()
