#!/usr/bin/env python3
"""The served depth_scale fitted on synthetic data: a checkpoint's depth_scale (scat-inspect)
times the mean per-image median ratio (median gt / median prediction) that a median-scaled
`scat-eval --json` of it measured on exact depth (TinyCity's validation drives). Prints it.

    scripts/fitted_scale.py BIN_DIR CKPT EVAL.json
"""
import json
import subprocess
import sys

bin_dir, ckpt, eval_json = sys.argv[1:4]
meta = json.loads(subprocess.run([f"{bin_dir}/scat-inspect", ckpt], check=True, capture_output=True, text=True).stdout)
unit = meta.get("inference", {}).get("depth_scale", 1.0)
scale = json.load(open(eval_json))["scale"]["mean"]
print(f"{scale * unit:.6f}")
