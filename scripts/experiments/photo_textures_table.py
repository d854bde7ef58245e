#!/usr/bin/env python3
"""Markdown table of docs/results/photo_textures/*.json (written by photo_textures.sh)."""
import glob, json, os, sys

results = sys.argv[1] if len(sys.argv) > 1 else "docs/results/photo_textures"
rows = []
for path in glob.glob(os.path.join(results, "*_step*.json")):
    r = json.load(open(path))
    rows.append((r["step"], r["arm"], r))
print("| step | arm | clip abs_rel | clip δ<1.25 | abs_rel, gt < 15 m | δ<1.25, gt < 15 m | abs_rel in metres | TinyCity test abs_rel |")
print("|---|---|---|---|---|---|---|---|")
for step, arm, r in sorted(rows, key=lambda t: (t[0], t[1])):
    c, n, m, t = r["clip"], r["clip"]["near"], r["clip_metric"], r["tinycity_plain_test"]
    print(f"| {step} | {arm} | {c['abs_rel']:.3f} | {c['a1']:.3f} | {n['abs_rel']:.3f} | {n['a1']:.3f} | {m['abs_rel']:.3f} | {t['abs_rel']:.3f} |")
