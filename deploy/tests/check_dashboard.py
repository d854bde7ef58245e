#!/usr/bin/env python3
"""Checks that the Grafana dashboard asks only for series that exist.

Every `scat_*` metric a panel queries must be one that scat-serve exports (the names
registered in server/metrics/metrics_reporter.cc, plus the histogram suffixes), and every
`scat:*` series must be a recording rule of deploy/prometheus/rules/scatdepth.yml. Exits 1
naming what is missing. Run by ctest (deploy_grafana_dashboard).
"""
import json
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
exported = set(re.findall(r'"(scat_[a-z_]+)"', (root / "server/metrics/metrics_reporter.cc").read_text()))
records = set(re.findall(r"record:\s*(\S+)", (root / "deploy/prometheus/rules/scatdepth.yml").read_text()))
dashboard = json.loads((root / "deploy/compose/grafana/dashboards/scatdepth.json").read_text())

def known(name):
    if name.startswith("scat:"):
        return name in records
    base = re.sub(r"_(bucket|sum|count)$", "", name)
    return name in exported or base in exported

problems = []
queries = 0
for panel in dashboard["panels"]:
    for target in panel.get("targets", []):
        queries += 1
        for name in re.findall(r"\bscat[_:][a-z0-9_:]+", target["expr"]):
            if not known(name):
                problems.append(f'panel "{panel["title"]}": {name} is neither exported nor recorded')
        if panel.get("datasource", {}).get("uid") != "prometheus":
            problems.append(f'panel "{panel["title"]}": not on the provisioned data source (uid prometheus)')
if len(exported) < 15 or len(records) < 5 or queries < 10:
    problems.append(f"too little found: {len(exported)} metrics, {len(records)} rules, {queries} queries")
for p in problems:
    print(p)
print(f"{queries} queries checked against {len(exported)} exported metrics and {len(records)} recording rules: "
      f"{len(problems)} problem(s)")
sys.exit(1 if problems else 0)
