#!/usr/bin/env python3
"""Static checks of deploy/docker/Dockerfile (CI cannot build the image: a full build inside
it takes longer than the test suite; deploy/docker/test-image.sh does that for real).

Checks: the three stages; the base image is a build ARG defaulting to Debian 12 slim; the
builder runs the same scripts/setup.sh and CMake build as CI; the runtime stages install no
-dev package and no compiler; both run as a non-root user; serve has STOPSIGNAL SIGTERM, a
HEALTHCHECK through `scat-client health`, EXPOSEs the ports scat-serve listens on by default
(read from server/config/server_options.h), ships the default model and builds every binary
it copies; every COPY source exists. Exits 1 naming each problem.
"""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
text = (root / "deploy/docker/Dockerfile").read_text()
lines = re.sub(r"\\\n", " ", text).splitlines()
problems = []

stages, current = {}, None
for line in lines:
    m = re.match(r"FROM\s+(\S+)(?:\s+AS\s+(\S+))?", line.strip(), re.I)
    if m:
        current = m.group(2) or f"stage{len(stages)}"
        stages[current] = {"from": m.group(1), "lines": []}
    elif current:
        stages[current]["lines"].append(line.strip())

def body(stage):
    return "\n".join(stages.get(stage, {}).get("lines", []))

for needed in ("builder", "runtime", "serve", "train"):
    if needed not in stages:
        problems.append(f"no stage named {needed}")
if not re.search(r"^ARG BASE_IMAGE=\S*debian:bookworm-slim$", text, re.M):
    problems.append("the base image is not an ARG BASE_IMAGE defaulting to debian:bookworm-slim")
if stages.get("builder", {}).get("from") != "${BASE_IMAGE}" or stages.get("runtime", {}).get("from") != "${BASE_IMAGE}":
    problems.append("builder and runtime must start FROM ${BASE_IMAGE}")
if "bash scripts/setup.sh" not in body("builder") or "cmake --build" not in body("builder"):
    problems.append("the builder does not run scripts/setup.sh and the CMake build")
for stage in ("runtime", "serve", "train"):
    b = body(stage)
    dev = re.findall(r"\b[a-z0-9.+-]+-dev\b", b)
    if dev:
        problems.append(f"{stage} installs development packages: {dev}")
    for tool in ("build-essential", "g++", "gcc", "cmake", "clang"):
        if re.search(rf"\b{re.escape(tool)}\b", b):
            problems.append(f"{stage} installs a compiler or build tool: {tool}")
for stage in ("serve", "train"):
    users = re.findall(r"^USER\s+(\S+)", body(stage), re.M)
    if not users or users[-1].split(":")[0] in ("root", "0"):
        problems.append(f"{stage} does not run as a non-root user")
serve = body("serve")
if not re.search(r"^STOPSIGNAL SIGTERM$", serve, re.M):
    problems.append("serve has no STOPSIGNAL SIGTERM")
if not re.search(r"^HEALTHCHECK .*scat-client health", serve, re.M):
    problems.append("serve has no HEALTHCHECK through scat-client health")
opts = (root / "server/config/server_options.h").read_text()
for field in ("port", "metrics_port"):
    m = re.search(rf"\bint {field} = (\d+);", opts)
    if not m:
        problems.append(f"cannot read the default {field} from server_options.h")
    elif not re.search(rf"^EXPOSE .*\b{m.group(1)}\b", serve, re.M):
        problems.append(f"serve does not EXPOSE the default {field} {m.group(1)}")
built = set(re.findall(r"\bscat-[a-z0-9-]+", body("builder").split("--target", 1)[-1]))
for stage in ("serve", "train"):
    for copied in re.findall(r"/build/bin/(scat-[a-z0-9-]+)", body(stage)):
        if copied not in built:
            problems.append(f"{stage} copies {copied}, which the builder does not build")
        if not list(root.glob(f"**/{copied.replace('scat-', '').replace('-', '_')}_main.cc")):
            problems.append(f"{stage} copies {copied}, which has no <name>_main.cc source")
for line in lines:
    m = re.match(r"COPY\s+(?!--from)(.+)\s+\S+$", line.strip())
    if m:
        for src in m.group(1).split():
            if src != "." and not (root / src).exists():
                problems.append(f"COPY source {src} does not exist")
if "models/default.ckpt" not in serve:
    problems.append("serve does not ship models/default.ckpt")

for p in problems:
    print(p)
print(f"Dockerfile: {len(stages)} stages checked, {len(problems)} problem(s)")
sys.exit(1 if problems else 0)
