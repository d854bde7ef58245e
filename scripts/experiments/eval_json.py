"""The metrics of one scat-eval --json file that the experiment scripts keep (imported by
their embedded summaries: sys.path.insert(0, "scripts/experiments"))."""
import json

KEEP = ["abs_rel", "sq_rel", "rmse", "rmse_log", "a1", "a2", "a3"]


def metrics(path):
    r = json.load(open(path))
    out = {k: r[k] for k in KEEP}
    if "near" in r:
        out["near"] = {k: r["near"][k] for k in KEEP}
    if "scale" in r:
        out["scale"] = r["scale"]
    out["num_images"] = r.get("num_images")
    return out
