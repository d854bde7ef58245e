#!/usr/bin/python3
"""Writes docs/results/table1_short.md from the runs and scat-eval JSON reports of table1.sh.

CE is normalised by our own baseline: CE_c = DEE_c(model) / DEE_c(baseline) per corruption,
mCE = 100 x their mean; mRR is RoboDepth's (independent of the reference). The corrupted-suite
columns are means over all corruption x severity cases.
"""
import argparse
import json
import os
import shutil

LABELS = {
    "baseline": "MonoDepth2 (baseline)",
    "da": "+ DA (offline corruption aug.)",
    "ada": "+ ADA (vanilla adversarial)",
    "scat": "+ SCAT",
    "cgs_only": "SCAT, CGS only (κ = 1)",
    "sdn_only": "SCAT, SDN only (no buffer/PCGrad/ramp)",
}
METRICS = ["abs_rel", "sq_rel", "rmse", "rmse_log", "a1", "a2", "a3"]
PAPER = """| | KITTI-C mCE ↓ | mRR ↑ | KITTI-C AbsRel | KITTI AbsRel | KITTI δ<1.25 |
|---|---|---|---|---|---|
| MonoDepth2 | 101.04 | 84.08 | 0.248 | 0.115 | 0.877 |
| + DA (offline aug.) | 97.72 | 84.96 | 0.227 | – | – |
| + ADA (vanilla adversarial) | 89.31 | 87.31 | 0.193 | 0.121 | 0.862 |
| + SCAT | 86.32 | 90.13 | 0.165 | 0.116 | 0.877 |

Paper ablation (KITTI / KITTI-C AbsRel): neither 0.121 / 0.193, CGS only 0.117 / 0.174,
SDN only 0.118 / 0.179, both 0.116 / 0.165."""


def load(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def suite_means(report):
    cases = report["robustness"]["cases"]
    return {k: sum(c[k] for c in cases) / len(cases) for k in METRICS}


def mce_against(report, reference):
    ref = {c["corruption"]: c["dee"] for c in reference["robustness"]["corruptions"]}
    ces = [c["dee"] / ref[c["corruption"]] for c in report["robustness"]["corruptions"] if ref.get(c["corruption"])]
    return 100.0 * sum(ces) / len(ces) if ces else float("nan")


def table(out, models, dataset, title):
    reports = {m: load(os.path.join(out, "eval", f"{m}_{dataset}.json")) for m in models}
    base = reports.get("baseline")
    if base is None or not any(reports.values()):
        return f"### {title}\n\nNot evaluated.\n"
    lines = [f"### {title}", "",
             "| model | mCE ↓ | mRR ↑ | abs_rel ↓ | sq_rel ↓ | rmse ↓ | rmse_log ↓ | δ<1.25 ↑ | δ<1.25² ↑ | δ<1.25³ ↑ "
             "| clean abs_rel ↓ | clean δ<1.25 ↑ | images |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for m in models:
        r = reports.get(m)
        if r is None:
            c = load(os.path.join(out, "eval", f"{m}_{dataset}_clean.json"))
            if c is not None:  # the robustness evaluation was refused (clean DEE >= 1)
                lines.append("| " + " | ".join([LABELS.get(m, m), "n/a", "n/a"] + ["n/a"] * 7 +
                                               [f"{c['abs_rel']:.3f}", f"{c['a1']:.3f}", str(c.get("num_images", ""))]) + " |")
            continue
        s = suite_means(r)
        lines.append("| " + " | ".join([LABELS.get(m, m), f"{mce_against(r, base):.2f}", f"{r['robustness']['mrr']:.2f}"] +
                                       [f"{s[k]:.3f}" for k in METRICS] +
                                       [f"{r['abs_rel']:.3f}", f"{r['a1']:.3f}", str(r.get("num_images", ""))]) + " |")
    lines.append("")
    lines.append("Corrupted-suite columns: means over the 18 corruptions x 5 severities. "
                 "mCE is normalised by our baseline (100 = the baseline). n/a: scat-eval refused the "
                 "robustness metrics because the model's clean DEE = (abs_rel - a1 + 1) / 2 is >= 1 "
                 "(RoboDepth's RR is undefined there); its clean metrics are shown.")
    return "\n".join(lines) + "\n"


def ablation(out):
    rows = [("neither (= ada)", "ada"), ("CGS only", "cgs_only"), ("SDN only", "sdn_only"), ("both (= scat)", "scat")]
    lines = ["| | clean abs_rel | corrupted abs_rel | mRR | TinyCity test |", "|---|---|---|---|---|"]
    for label, m in rows:
        r = load(os.path.join(out, "eval", f"{m}_tinycity.json"))
        if r is None:
            c = load(os.path.join(out, "eval", f"{m}_tinycity_clean.json"))
            lines.append(f"| {label} | {c['abs_rel']:.3f} | n/a | n/a | clean DEE >= 1 |" if c else f"| {label} | – | – | – | not run |")
            continue
        s = suite_means(r)
        lines.append(f"| {label} | {r['abs_rel']:.3f} | {s['abs_rel']:.3f} | {r['robustness']['mrr']:.2f} | |")
    return "\n".join(lines) + "\n"


def cosines(out, models, results_dir):
    lines = ["| model | steps | mean cos | share negative | histogram |", "|---|---|---|---|---|"]
    for m in models:
        h = load(os.path.join(out, "runs", m, "grad_cos.json"))
        if h is None:
            continue
        png = os.path.join(out, "runs", m, "grad_cos.png")
        name = f"table1_{m}_grad_cos.png"
        if os.path.exists(png):
            shutil.copyfile(png, os.path.join(results_dir, name))
        lines.append(f"| {LABELS.get(m, m)} | {h['total']} | {h['mean']:.3f} | {100 * h['fraction_negative']:.1f} % | ![]({name}) |")
    return "\n".join(lines) + "\n"


def timings(out, models):
    secs = {}
    for m in models:
        p = os.path.join(out, "runs", m, "done")
        if os.path.exists(p):
            with open(p) as f:
                secs[m] = float(f.read().strip() or 0)
    base = secs.get("baseline")
    lines = ["| model | training wall time | vs baseline |", "|---|---|---|"]
    for m, s in secs.items():
        ratio = f"{s / base:.2f}x" if base else "–"
        lines.append(f"| {LABELS.get(m, m)} | {s / 60:.1f} min | {ratio} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--models", required=True)
    ap.add_argument("--results", required=True)
    ap.add_argument("--budget", required=True)
    a = ap.parse_args()
    models = a.models.split()
    results_dir = os.path.dirname(a.results) or "."
    doc = ["# Table 1 on TinyCity and the real KITTI clip", "",
           "Written by `scripts/experiments/table1.sh` (do not edit by hand; rerun it).", "",
           f"Budget: `{a.budget}`. Every model starts from the same supervised TinyCity pre-training "
           "(PRETRAIN_STEPS; from random weights when 0), then trains with the same seed and step budget "
           "(`train.max_steps`) and is evaluated from its `last.ckpt`.", "",
           table(a.out, models, "tinycity", "TinyCity test split (annotated exact depth), 18 x 5 corruptions"),
           table(a.out, models, "clip", "Real KITTI clip (Velodyne ground truth), 18 x 5 corruptions"),
           "### Ablation (TinyCity)", "", ablation(a.out),
           "### Gradient cosine cos(g_clean, g_adv) over training", "", cosines(a.out, models, results_dir),
           "### Training cost", "", timings(a.out, models),
           "### The paper's numbers (MonoDepth2 R18, 640x192, KITTI; for shape only)", "", PAPER, ""]
    notes = os.path.join(results_dir, "table1_short_notes.md")
    if os.path.exists(notes):  # hand-written reading of the last run, kept across reruns
        with open(notes) as f:
            doc[4:4] = [f.read()]
    tmp = a.results + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(doc))
    os.replace(tmp, a.results)


if __name__ == "__main__":
    main()
