#!/usr/bin/env python3
"""Offline checks of the Kubernetes manifests in deploy/k8s (no cluster, no network).

Renders every kustomization under deploy/k8s/overlays/ and deploy/k8s/prometheus-adapter with
`kubectl kustomize`, parses the output with python3-yaml and checks it against facts read from
the sources at test time, so a renamed health service, config key, flag or metric fails here:

- every object has apiVersion, kind, metadata.name, one namespace per overlay, no Secret;
  every component under deploy/k8s/components is used by an overlay (so it is rendered);
- scat-serve's command line, as the image's ENTRYPOINT (deploy/docker/Dockerfile) builds it
  from the container's env and args, uses only flags scat-serve defines (its option table in
  server/config/server_options.cc and serve_main.cc); its --port and
  --metrics-port equal the container ports, the probes' ports and the Services' target ports;
- without TLS the startup/readiness/liveness probes are native gRPC probes whose `service:`
  names are those server/ registers with SetServingStatus (readiness and startup on the one
  that follows readiness); with TLS (which the kubelet's gRPC probe cannot speak) they are
  `scat-client health` over TLS to the gRPC port, or a TCP check for liveness;
- the ConfigMap's YAML uses only sections and keys server/config/server_options.cc accepts;
  the --tls-*/--auth-token-file files lie in mounted Secrets, --config in the ConfigMap;
- terminationGracePeriodSeconds > preStop sleep + drain delay + drain grace (config, flags,
  or the defaults in server_options.h); non-root, read-only root fs, /tmp an emptyDir;
  memory request/limit cover the measured resident size (docs/deploy.md);
- the metrics Service's port and prometheus.io annotations match the metrics port; a
  ServiceMonitor selects it; the HPA targets the Deployment by its rendered name, its Pods
  metric is one the prometheus-adapter rule serves, and that rule's series and label exist in
  server/metrics and in deploy/prometheus/rules; the PDB selects the pods and can be met;
- dev has one pod without TLS; production has TLS, a token, an HPA with minReplicas >= 2,
  a PDB;
- the training Jobs run scat-train with --set keys trainer/train/config.cc binds; the Indexed
  Job has completionMode Indexed, RANK from the completion index, WORLD_SIZE = completions,
  and MASTER_ADDR naming pod 0 under its headless Service.

Exits 77 (skipped) when kubectl or python3-yaml is missing, 1 naming each problem.
"""
import json
import math
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

try:
    import yaml
except ImportError:
    print("SKIP: python3-yaml (import yaml) is not installed")
    sys.exit(77)

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
k8s = root / "deploy/k8s"
kubectl = shutil.which("kubectl")
if not kubectl:
    print("SKIP: kubectl not found (the check renders the overlays with `kubectl kustomize`)")
    sys.exit(77)

problems = []


def fail(msg):
    problems.append(msg)


def src(rel):
    return (root / rel).read_text()


# Measured resident size of scat-serve with models/default.ckpt (docs/deploy.md, "Kubernetes"):
# ready, and the peak after 16 concurrent 1920x1080 frames.
MEASURED_READY_RSS_MIB = 310
MEASURED_PEAK_RSS_MIB = 977

# ---------------------------------------------------------------- facts from the sources
server_text = "\n".join(p.read_text() for p in sorted((root / "server").rglob("*")) if p.suffix in (".h", ".cc"))
constants = dict(re.findall(r'constexpr\s+const\s+char\s*\*\s*(\w+)\s*=\s*"([^"]*)"', server_text))
live_services, ready_services = set(), set()
for name, status in re.findall(r'SetServingStatus\(\s*("[^"]*"|\w+)\s*,\s*([^)]+?)\s*\)', server_text):
    service = name[1:-1] if name.startswith('"') else constants.get(name)
    if service is None:
        fail(f"cannot resolve the health service name {name} in server/")
        continue
    (live_services if status == "true" else ready_services).add(service)
health_services = live_services | ready_services
if not ready_services:
    fail("no readiness health service (SetServingStatus with a variable status) found in server/")

client_health = re.search(r"int HealthCmd\(.*?\n}\n", src("clients/client_main.cc"), re.S)
client_services = set(re.findall(r'HealthCheck\("([^"]*)"', client_health.group(0))) if client_health else set()
if not client_services & ready_services:
    fail(f"`scat-client health` checks {sorted(client_services)}, none of the readiness services {sorted(ready_services)}")

# Config keys and flags: the option table in server_options.cc, one entry per option:
#   F("section.key", &O::member, "--flag" or "", "description")  or
#   At("section.key", [](O& o) -> OptionField { return &o.nested.member; }, "--flag" or "", ...)
opts_cc = src("server/config/server_options.cc")
config_keys = {}
table_flags = {}  # flag -> the member it sets
for m in re.finditer(r'\b(?:F|At)\(\s*"(\w+)\.(\w+)",\s*(?:&O::(\w+)|\[\]\(O& o\) -> OptionField \{ return &o\.([\w.]+); \}),'
                     r'\s*"(--[a-z0-9-]+)?"', opts_cc):
    section, key, member, path, flag = m.groups()
    config_keys.setdefault(section, set()).add(key)
    if flag:
        table_flags[flag] = member or path.split(".")[-1]
if not config_keys.get("server") or "drain_grace_seconds" not in config_keys["server"]:
    fail("cannot read the config keys from server/config/server_options.cc")

opts_h = src("server/config/server_options.h")


def default_of(field):
    m = re.search(rf"\b(?:int|double|int64_t)\s+{field}\s*=\s*([0-9.]+)", opts_h)
    if not m:
        fail(f"cannot read the default of {field} from server_options.h")
        return 0.0
    return float(m.group(1))


# scat-serve's flags: the table's (a bool option's flag takes no value) and serve_main.cc's own.
serve_main = src("server/serve_main.cc")
option_headers = "".join(src(h) for h in ["server/config/server_options.h", "server/engine/batcher.h",
                                             "server/probe/live_probe.h", "core/estimator/depth_estimator.h"])
bool_flags = set(re.findall(r'add_flag\("(--[a-z0-9-]+)"', serve_main))
value_flags = set(re.findall(r'add_option\("(--[a-z0-9-]+)"', serve_main))
for flag, member in table_flags.items():
    (bool_flags if re.search(rf"\bbool\s+{member}\b", option_headers) else value_flags).add(flag)
if "--port" not in value_flags or "--tls-cert" not in value_flags or "--tls-require-client-cert" not in bool_flags:
    fail("cannot read scat-serve's flags from server/config/server_options.cc and server/serve_main.cc")

metrics_cc = src("server/metrics/metrics_reporter.cc")
metric_names = set(re.findall(r'\.Name\("(\w+)"\)', metrics_cc))
metric_labels = set(re.findall(r'\{\{"(\w+)",\s*"(\w+)"\}\}', metrics_cc))
prom_rules = src("deploy/prometheus/rules/scatdepth.yml")

train_keys = set(re.findall(r'Bind\("([a-z0-9_.]+)"', src("trainer/train/config.cc")))
if "train.mode" not in train_keys:
    fail("cannot read scat-train's config keys from trainer/train/config.cc")

# The serve and train stages of the Dockerfile: ENV defaults and ENTRYPOINT.
docker = re.sub(r"\\\n", " ", src("deploy/docker/Dockerfile"))
stages, current = {}, None
for line in docker.splitlines():
    m = re.match(r"FROM\s+\S+(?:\s+AS\s+(\S+))?", line.strip(), re.I)
    if m:
        current = m.group(1)
        stages[current] = []
    elif current:
        stages[current].append(line.strip())


def stage_env(stage):
    env = {}
    for line in stages.get(stage, []):
        if line.startswith("ENV "):
            for k, v in re.findall(r"(\w+)=(\S*)", line[4:]):
                env[k] = v
    return env


def stage_entrypoint(stage):
    for line in stages.get(stage, []):
        if line.startswith("ENTRYPOINT "):
            return json.loads(line[len("ENTRYPOINT "):])
    fail(f"no ENTRYPOINT in the Dockerfile's {stage} stage")
    return []


serve_env_defaults, serve_entry = stage_env("serve"), stage_entrypoint("serve")

# ---------------------------------------------------------------- render every kustomization
targets = sorted(p.parent for p in (k8s / "overlays").glob("*/kustomization.yaml"))
targets.append(k8s / "prometheus-adapter")
for needed in ("dev", "production"):
    if k8s / "overlays" / needed not in targets:
        fail(f"no overlay deploy/k8s/overlays/{needed}")
rendered = {}
for t in targets:
    name = str(t.relative_to(k8s))
    r = subprocess.run([kubectl, "kustomize", str(t)], capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"{name}: kubectl kustomize failed: {r.stderr.strip()}")
        continue
    try:
        rendered[name] = [d for d in yaml.safe_load_all(r.stdout) if d]
    except yaml.YAMLError as e:
        fail(f"{name}: rendered YAML does not parse: {e}")
used_components = set()
for t in targets:
    text = (t / "kustomization.yaml").read_text()
    for c in re.findall(r"components/([\w-]+)", text):
        used_components.add(c)
for c in sorted(p.parent.name for p in (k8s / "components").glob("*/kustomization.yaml")):
    if c not in used_components:
        fail(f"components/{c} is used by no overlay, so nothing renders or checks it")


def matches(selector, labels):
    return bool(selector) and all(labels.get(k) == v for k, v in selector.items())


def env_of(container, defaults):
    """The container's environment as the process sees it (resourceFieldRef resolved)."""
    env = dict(defaults)
    limits = container.get("resources", {}).get("limits", {})
    for e in container.get("env", []):
        if "value" in e:
            env[e["name"]] = str(e["value"])
        elif "job-completion-index" in e.get("valueFrom", {}).get("fieldRef", {}).get("fieldPath", ""):
            env[e["name"]] = "0"  # the first index
        elif "resourceFieldRef" in e.get("valueFrom", {}):
            ref = e["valueFrom"]["resourceFieldRef"]
            res = ref["resource"]
            if res == "limits.cpu" and "cpu" in limits:
                env[e["name"]] = str(math.ceil(cpu_cores(limits["cpu"])))
            else:
                env[e["name"]] = "<" + res + ">"
        else:
            env[e["name"]] = "<valueFrom>"
    return env


def cpu_cores(q):
    q = str(q)
    return float(q[:-1]) / 1000 if q.endswith("m") else float(q)


def mib(q):
    q = str(q)
    units = {"Ki": 1 / 1024, "Mi": 1, "Gi": 1024, "K": 1e3 / 2**20, "M": 1e6 / 2**20, "G": 1e9 / 2**20}
    for u, f in units.items():
        if q.endswith(u):
            return float(q[: -len(u)]) * f
    return float(q) / 2**20


def run_stubbed(script_argv, env, stub_name, stub_path_replace=None):
    """Runs a container's shell command with `stub_name` printing its argv; returns the argv."""
    with tempfile.TemporaryDirectory() as tmp:
        stub = pathlib.Path(tmp) / stub_name
        stub.write_text("#!/bin/sh\nprintf '%s\\0' \"$@\"\n")
        stub.chmod(0o755)
        argv = list(script_argv)
        if stub_path_replace:
            argv = [a.replace(stub_path_replace, str(stub)) for a in argv]
        full_env = {"PATH": f"{tmp}:/usr/bin:/bin", "HOME": tmp}
        full_env.update({k: v for k, v in env.items() if k != "PATH"})
        r = subprocess.run(argv, env=full_env, cwd=tmp, capture_output=True, text=True)
        if r.returncode != 0:
            return None, r.stderr
        return r.stdout.split("\0")[:-1], ""


def parse_flags(argv, where):
    """scat-serve's argv -> {flag: value}; unknown or repeated flags are problems."""
    flags, i = {}, 0
    while i < len(argv):
        a = argv[i]
        if a in bool_flags:
            value = True
        elif a in value_flags:
            if i + 1 >= len(argv):
                fail(f"{where}: {a} has no value")
                break
            i += 1
            value = argv[i]
        else:
            fail(f"{where}: scat-serve would be given {a!r}, which is not one of its flags (server/serve_main.cc)")
            i += 2 if i + 1 < len(argv) and not argv[i + 1].startswith("--") else 1
            continue
        if a in flags:
            fail(f"{where}: scat-serve would be given {a} twice")
        flags[a] = value
        i += 1
    return flags


def mount_for(path, container, volumes):
    """The (volumeMount, volume) a file path lies under, deepest mount first."""
    best = None
    for vm in container.get("volumeMounts", []):
        mp = vm["mountPath"].rstrip("/")
        if path == mp or path.startswith(mp + "/"):
            if best is None or len(mp) > len(best[0]["mountPath"].rstrip("/")):
                best = (vm, volumes.get(vm["name"], {}))
    return best


def check_security(where, pod, container):
    psc, csc = pod.get("securityContext", {}), container.get("securityContext", {})
    user = csc.get("runAsUser", psc.get("runAsUser"))
    if user != 10001:
        fail(f"{where}: runAsUser is {user}, not the image's user 10001")
    if not (csc.get("runAsNonRoot", psc.get("runAsNonRoot")) is True):
        fail(f"{where}: runAsNonRoot is not true")
    if csc.get("readOnlyRootFilesystem") is not True:
        fail(f"{where}: readOnlyRootFilesystem is not true")
    if csc.get("allowPrivilegeEscalation") is not False:
        fail(f"{where}: allowPrivilegeEscalation is not false")
    volumes = {v["name"]: v for v in pod.get("volumes", [])}
    tmp = [vm for vm in container.get("volumeMounts", []) if vm["mountPath"].rstrip("/") == "/tmp"]
    if not tmp or "emptyDir" not in volumes.get(tmp[0]["name"], {}):
        fail(f"{where}: /tmp is not an emptyDir (the root filesystem is read-only)")
    return volumes


def resolve_target_port(target, container):
    if isinstance(target, int):
        return target
    for p in container.get("ports", []):
        if p.get("name") == target:
            return p["containerPort"]
    return None


def prestop_seconds(container, where):
    pre = container.get("lifecycle", {}).get("preStop")
    if not pre:
        fail(f"{where}: no preStop hook (endpoints should go before SIGTERM)")
        return 0.0
    if "sleep" in pre:
        return float(pre["sleep"]["seconds"])
    cmd = pre.get("exec", {}).get("command", [])
    if len(cmd) == 2 and cmd[0].endswith("sleep"):
        return float(cmd[1])
    fail(f"{where}: preStop is not a plain sleep ({pre}); cannot add up the shutdown time")
    return 0.0


def config_from(path, container, volumes, configmaps, where):
    found = mount_for(path, container, volumes)
    if not found or "configMap" not in found[1]:
        fail(f"{where}: --config {path} is not inside a mounted ConfigMap")
        return {}
    vm, vol = found
    cm = configmaps.get(vol["configMap"]["name"])
    if cm is None:
        fail(f"{where}: the ConfigMap {vol['configMap']['name']} mounted for --config is not in the render")
        return {}
    key = vm.get("subPath") or path[len(vm["mountPath"].rstrip("/")) + 1:]
    if key not in cm.get("data", {}):
        fail(f"{where}: the ConfigMap {cm['metadata']['name']} has no key {key} for --config {path}")
        return {}
    try:
        cfg = yaml.safe_load(cm["data"][key]) or {}
    except yaml.YAMLError as e:
        fail(f"{where}: {key} in the ConfigMap is not valid YAML: {e}")
        return {}
    if not isinstance(cfg, dict):
        fail(f"{where}: {key}: the top level must be a mapping")
        return {}
    for section, body in cfg.items():
        if section not in config_keys:
            fail(f"{where}: {key}: unknown section '{section}' (server_options.cc knows {sorted(config_keys)})")
            continue
        if not isinstance(body, dict):
            fail(f"{where}: {key}: '{section}' must be a mapping")
            continue
        for k in body:
            if k not in config_keys[section]:
                fail(f"{where}: {key}: unknown key '{section}.{k}' (scat-serve refuses to start)")
    return cfg


def check_exec_health(probe, kind, grpc_port, container, volumes, where):
    cmd = probe.get("exec", {}).get("command", [])
    if not cmd or not cmd[0].endswith("scat-client") or "health" not in cmd:
        fail(f"{where}: {kind} under TLS is not `scat-client ... health` ({cmd})")
        return
    binary = pathlib.PurePosixPath(cmd[0])
    shipped = any(line.startswith("COPY ") and line.rstrip("/").endswith(str(binary.parent)) and
                  re.search(rf"/{re.escape(binary.name)}\b", line) for line in stages.get("serve", []))
    if not shipped:
        fail(f"{where}: {kind} runs {cmd[0]}, which the Dockerfile's serve stage does not install")
    opts = {cmd[i]: cmd[i + 1] for i in range(1, len(cmd) - 1) if cmd[i].startswith("--")}
    server = opts.get("--server", "")
    host, _, port = server.rpartition(":")
    if host not in ("127.0.0.1", "localhost", "[::1]") or port != str(grpc_port):
        fail(f"{where}: {kind}'s --server {server!r} is not this pod's gRPC port {grpc_port}")
    ca = opts.get("--tls-ca")
    found = mount_for(ca, container, volumes) if ca else None
    if not found or "secret" not in found[1]:
        fail(f"{where}: {kind}'s --tls-ca {ca} is not in a mounted Secret")


# ---------------------------------------------------------------- the overlays
adapter_metrics = set()
for doc in rendered.get("prometheus-adapter", []):
    if doc.get("kind") != "ConfigMap":
        continue
    cfg = yaml.safe_load(doc.get("data", {}).get("config.yaml", "")) or {}
    for rule in cfg.get("rules", []):
        series = re.match(r"\s*(\w+)", rule.get("seriesQuery", ""))
        metric = series.group(1) if series else None
        if metric not in metric_names:
            fail(f"prometheus-adapter: rule series {metric} is not a metric scat-serve exports (server/metrics)")
        for label, value in re.findall(r'(\w+)="(\w+)"', rule.get("metricsQuery", "")):
            if (label, value) not in metric_labels:
                fail(f"prometheus-adapter: {metric} has no series with {label}=\"{value}\" in server/metrics")
            elif f'{metric}{{{label}="{value}"}}' not in prom_rules:
                fail(f"prometheus-adapter: {metric}{{{label}=\"{value}\"}} differs from deploy/prometheus/rules")
        overrides = rule.get("resources", {}).get("overrides", {})
        if overrides.get("pod", {}).get("resource") != "pod":
            fail(f"prometheus-adapter: the rule for {metric} does not map the pod label to pods (a Pods metric needs it)")
        adapter_metrics.add(rule.get("name", {}).get("as") or metric)
if not adapter_metrics:
    fail("prometheus-adapter: no rule found in a ConfigMap key config.yaml")

serving_overlays, objects_checked = 0, 0
for name, docs in sorted(rendered.items()):
    namespaces = set()
    for i, d in enumerate(docs):
        objects_checked += 1
        for field in ("apiVersion", "kind"):
            if not d.get(field):
                fail(f"{name}: object {i} has no {field}")
        if not d.get("metadata", {}).get("name"):
            fail(f"{name}: object {i} ({d.get('kind')}) has no metadata.name")
        namespaces.add(d.get("metadata", {}).get("namespace"))
        if d.get("kind") == "Secret":
            fail(f"{name}: renders a Secret ({d['metadata'].get('name')}); secrets are the user's, not committed")
    if len(namespaces) != 1 or None in namespaces:
        fail(f"{name}: objects are not all in one namespace: {sorted(map(str, namespaces))}")
    by_kind = {}
    for d in docs:
        by_kind.setdefault(d.get("kind"), []).append(d)
    configmaps = {d["metadata"]["name"]: d for d in by_kind.get("ConfigMap", [])}
    services = by_kind.get("Service", [])

    # ---- scat-serve
    for dep in by_kind.get("Deployment", []):
        pod = dep["spec"]["template"]["spec"]
        labels = dep["spec"]["template"]["metadata"].get("labels", {})
        for c in pod.get("containers", []):
            if not c.get("image", "").split("/")[-1].startswith("scatdepth-serve"):
                continue
            serving_overlays += 1
            where = f"{name}: Deployment/{dep['metadata']['name']}"
            if not matches(dep["spec"]["selector"].get("matchLabels"), labels):
                fail(f"{where}: the selector does not match the pod labels")
            volumes = check_security(where, pod, c)
            env = env_of(c, serve_env_defaults)
            if c.get("command"):
                fail(f"{where}: overrides the image's entry point; the checks assume it")
            argv, err = run_stubbed(["/bin/sh", "-c", serve_entry[2], *serve_entry[3:], *c.get("args", [])],
                                    env, "scat-serve", "/usr/local/bin/scat-serve")
            if argv is None:
                fail(f"{where}: the entry point does not run: {err}")
                continue
            flags = parse_flags(argv, where)
            grpc_port, metrics_port = int(flags.get("--port", -1)), int(flags.get("--metrics-port", -1))
            ports = {p.get("name"): p["containerPort"] for p in c.get("ports", [])}
            if ports.get("grpc") != grpc_port:
                fail(f"{where}: containerPort grpc {ports.get('grpc')} != scat-serve --port {grpc_port}")
            if ports.get("metrics") != metrics_port:
                fail(f"{where}: containerPort metrics {ports.get('metrics')} != --metrics-port {metrics_port}")

            cfg = config_from(flags["--config"], c, volumes, configmaps, where) if "--config" in flags else {}
            server_cfg = cfg.get("server", {}) if isinstance(cfg.get("server"), dict) else {}
            grace = float(flags.get("--drain-grace-seconds", server_cfg.get("drain_grace_seconds",
                                                                             default_of("drain_grace_seconds"))))
            delay = float(server_cfg.get("drain_delay_seconds", default_of("drain_delay_seconds")))
            torch_threads = int(flags.get("--torch-threads", server_cfg.get("torch_threads", 0)))
            if torch_threads == 0 and not str(env.get("OMP_NUM_THREADS", "")).isdigit():
                fail(f"{where}: torch_threads is 0 and OMP_NUM_THREADS is not set: LibTorch would use every node core")

            model = flags.get("--model", "")
            found = mount_for(model, c, volumes)
            if found is None and model != serve_env_defaults.get("SCAT_MODEL"):
                fail(f"{where}: --model {model} is neither the image's model nor on a mounted volume")
            if found is not None and "persistentVolumeClaim" not in found[1]:
                fail(f"{where}: --model {model} is on a volume that is not a PersistentVolumeClaim")

            tls = "--tls-cert" in flags
            if tls != ("--tls-key" in flags):
                fail(f"{where}: --tls-cert and --tls-key go together")
            for f in ("--tls-cert", "--tls-key", "--tls-client-ca", "--auth-token-file"):
                if f not in flags:
                    continue
                found = mount_for(flags[f], c, volumes)
                if not found or "secret" not in found[1]:
                    fail(f"{where}: {f} {flags[f]} is not in a mounted Secret")
                    continue
                vm, vol = found
                items = [it["path"] for it in vol["secret"].get("items", [])]
                rel = flags[f][len(vm["mountPath"].rstrip("/")) + 1:]
                if items and rel not in items:
                    fail(f"{where}: {f} {flags[f]}: the Secret volume only projects {items}")

            # Probes.
            for kind in ("startupProbe", "readinessProbe", "livenessProbe"):
                probe = c.get(kind)
                if not probe:
                    fail(f"{where}: no {kind}")
                    continue
                if "grpc" in probe:
                    if tls:
                        fail(f"{where}: {kind} is a native gRPC probe, which dials plaintext, against a TLS server")
                    g = probe["grpc"]
                    if g.get("port") != grpc_port:
                        fail(f"{where}: {kind} gRPC port {g.get('port')} != scat-serve --port {grpc_port}")
                    service = g.get("service", "")
                    if service not in health_services:
                        fail(f"{where}: {kind} service {service!r} is not a health service scat-serve registers "
                             f"({sorted(health_services)})")
                    elif kind != "livenessProbe" and service not in ready_services:
                        fail(f"{where}: {kind} service {service!r} stays SERVING while loading and draining; "
                             f"use the readiness one ({sorted(ready_services)})")
                elif "exec" in probe:
                    check_exec_health(probe, kind, grpc_port, c, volumes, where)
                elif "tcpSocket" in probe and kind == "livenessProbe":
                    if resolve_target_port(probe["tcpSocket"]["port"], c) != grpc_port:
                        fail(f"{where}: livenessProbe TCP port {probe['tcpSocket']['port']} != gRPC port {grpc_port}")
                else:
                    fail(f"{where}: {kind} is neither a gRPC probe nor scat-client health ({sorted(probe)})")

            # Shutdown.
            total = prestop_seconds(c, where) + delay + grace
            tgps = pod.get("terminationGracePeriodSeconds", 30)
            if not tgps > total:
                fail(f"{where}: terminationGracePeriodSeconds {tgps} is not above preStop + drain delay + drain "
                     f"grace = {total:g} s")

            # Resources.
            res = c.get("resources", {})
            for part in ("requests", "limits"):
                for r in ("cpu", "memory"):
                    if r not in res.get(part, {}):
                        fail(f"{where}: no {part}.{r}")
            if "memory" in res.get("limits", {}) and mib(res["limits"]["memory"]) < MEASURED_PEAK_RSS_MIB:
                fail(f"{where}: memory limit {res['limits']['memory']} is below the measured peak RSS "
                     f"{MEASURED_PEAK_RSS_MIB} MiB")
            if "memory" in res.get("requests", {}) and mib(res["requests"]["memory"]) < MEASURED_READY_RSS_MIB:
                fail(f"{where}: memory request {res['requests']['memory']} is below the measured ready RSS "
                     f"{MEASURED_READY_RSS_MIB} MiB")

            # Services over these pods.
            pod_services = [s for s in services if matches(s["spec"].get("selector"), labels)]
            headless = [s for s in pod_services if s["spec"].get("clusterIP") == "None"
                        and any(resolve_target_port(p.get("targetPort", p["port"]), c) == grpc_port
                                for p in s["spec"]["ports"])]
            if not headless:
                fail(f"{where}: no headless Service (clusterIP: None) targets the gRPC port {grpc_port}")
            metrics_svcs = [s for s in pod_services
                            if any(resolve_target_port(p.get("targetPort", p["port"]), c) == metrics_port
                                   for p in s["spec"]["ports"])]
            if not metrics_svcs:
                fail(f"{where}: no Service targets the metrics port {metrics_port}")
            for s in pod_services:
                for p in s["spec"]["ports"]:
                    if resolve_target_port(p.get("targetPort", p["port"]), c) not in (grpc_port, metrics_port):
                        fail(f"{name}: Service/{s['metadata']['name']} port {p.get('name')} targets "
                             f"{p.get('targetPort')}, which scat-serve does not listen on")
            for s in metrics_svcs:
                ann = s["metadata"].get("annotations", {})
                sname = f"{name}: Service/{s['metadata']['name']}"
                if ann.get("prometheus.io/scrape") != "true":
                    fail(f"{sname}: no prometheus.io/scrape: \"true\"")
                if ann.get("prometheus.io/port") != str(metrics_port):
                    fail(f"{sname}: prometheus.io/port {ann.get('prometheus.io/port')} != metrics port {metrics_port}")
                if ann.get("prometheus.io/path", "/metrics") != "/metrics":
                    fail(f"{sname}: prometheus.io/path {ann.get('prometheus.io/path')} is not /metrics")
            for sm in by_kind.get("ServiceMonitor", []):
                sel = sm["spec"].get("selector", {}).get("matchLabels", {})
                hits = [s for s in metrics_svcs if matches(sel, s["metadata"].get("labels", {}))]
                if not hits:
                    fail(f"{name}: ServiceMonitor/{sm['metadata']['name']} selects no metrics Service")
                for ep in sm["spec"].get("endpoints", []):
                    names = {p.get("name") for s in hits for p in s["spec"]["ports"]
                             if resolve_target_port(p.get("targetPort", p["port"]), c) == metrics_port}
                    if ep.get("port") not in names:
                        fail(f"{name}: ServiceMonitor endpoint port {ep.get('port')} is not the metrics port's "
                             f"name {sorted(map(str, names))}")
                    if ep.get("path", "/metrics") != "/metrics":
                        fail(f"{name}: ServiceMonitor path {ep.get('path')} is not /metrics")

            # Scaling.
            hpas = [h for h in by_kind.get("HorizontalPodAutoscaler", [])
                    if h["spec"]["scaleTargetRef"].get("name") == dep["metadata"]["name"]]
            for h in by_kind.get("HorizontalPodAutoscaler", []):
                ref = h["spec"]["scaleTargetRef"]
                if h not in hpas or ref.get("kind") != "Deployment" or ref.get("apiVersion") != "apps/v1":
                    fail(f"{name}: HPA/{h['metadata']['name']} targets {ref}, not Deployment "
                         f"{dep['metadata']['name']} (apps/v1)")
                if h.get("apiVersion") != "autoscaling/v2":
                    fail(f"{name}: HPA/{h['metadata']['name']} is {h.get('apiVersion')}, not autoscaling/v2")
                kinds = {m["type"] for m in h["spec"].get("metrics", [])}
                if not {"Resource", "Pods"} <= kinds:
                    fail(f"{name}: HPA/{h['metadata']['name']} does not scale on both CPU and a Pods metric")
                for m in h["spec"].get("metrics", []):
                    if m["type"] == "Pods" and m["pods"]["metric"]["name"] not in adapter_metrics:
                        fail(f"{name}: HPA Pods metric {m['pods']['metric']['name']} is not served by the "
                             f"prometheus-adapter rules ({sorted(adapter_metrics)})")
                    if m["type"] == "Resource" and m["resource"]["name"] == "cpu" and "cpu" not in res.get("requests", {}):
                        fail(f"{name}: HPA on CPU utilisation needs a CPU request")
            if hpas and "replicas" in dep["spec"]:
                fail(f"{where}: has spec.replicas although HPA/{hpas[0]['metadata']['name']} owns the count "
                     f"(every kubectl apply would reset it)")
            min_replicas = hpas[0]["spec"].get("minReplicas", 1) if hpas else dep["spec"].get("replicas", 1)
            for pdb in by_kind.get("PodDisruptionBudget", []):
                if not matches(pdb["spec"].get("selector", {}).get("matchLabels"), labels):
                    fail(f"{name}: PDB/{pdb['metadata']['name']} does not select the scat-serve pods")
                if isinstance(pdb["spec"].get("minAvailable"), int) and pdb["spec"]["minAvailable"] >= min_replicas:
                    fail(f"{name}: PDB minAvailable {pdb['spec']['minAvailable']} >= {min_replicas} replicas "
                         f"blocks every node drain")
                if pdb["spec"].get("maxUnavailable") in (0, "0%"):
                    fail(f"{name}: PDB maxUnavailable 0 blocks every node drain")

            overlay = name.split("/")[-1]
            if overlay == "dev":
                if min_replicas != 1 or tls or hpas:
                    fail(f"{where}: dev should be one pod without TLS or HPA (replicas {min_replicas}, tls {tls})")
            if overlay.startswith("production"):
                if not tls or "--auth-token-file" not in flags:
                    fail(f"{where}: production must serve TLS with a bearer token")
                if not hpas or min_replicas < 2:
                    fail(f"{where}: production needs an HPA with minReplicas >= 2 (has {min_replicas})")
                if not by_kind.get("PodDisruptionBudget"):
                    fail(f"{where}: production has no PodDisruptionBudget")

    # ---- scat-train Jobs
    for job in by_kind.get("Job", []):
        pod = job["spec"]["template"]["spec"]
        labels = job["spec"]["template"]["metadata"].get("labels", {})
        for c in pod.get("containers", []):
            if not c.get("image", "").split("/")[-1].startswith("scatdepth-train"):
                continue
            where = f"{name}: Job/{job['metadata']['name']}"
            volumes = check_security(where, pod, c)
            env = env_of(c, stage_env("train"))
            if c.get("command"):
                argv, err = run_stubbed([*c["command"], *c.get("args", [])], env, "scat-train")
            else:
                argv, err = c.get("args", []), ""
            if argv is None:
                fail(f"{where}: the command does not run: {err}")
                continue
            script = " ".join(c.get("command", []) + c.get("args", []))
            if "--resume" not in script or "last.ckpt" not in script:
                fail(f"{where}: a retried pod does not resume (scat-train refuses a run folder with a last.ckpt)")
            opts = {}
            for i, a in enumerate(argv):
                if a == "--set":
                    key = argv[i + 1].split("=", 1)[0]
                    if key not in train_keys:
                        fail(f"{where}: --set {key} is not a scat-train key (trainer/train/config.cc)")
                elif a in ("--data", "--output", "--config"):
                    opts[a] = argv[i + 1]
            for needed in ("--data", "--output"):
                if needed not in opts:
                    fail(f"{where}: scat-train gets no {needed}")
                else:
                    found = mount_for(opts[needed], c, volumes)
                    if not found or "persistentVolumeClaim" not in found[1]:
                        fail(f"{where}: {needed} {opts[needed]} is not on a PersistentVolumeClaim")
            if not str(env.get("OMP_NUM_THREADS", "")).isdigit():
                fail(f"{where}: OMP_NUM_THREADS is not set (train.threads 0 would use every node core)")

            if job["spec"].get("completionMode") == "Indexed" or "MASTER_ADDR" in env:
                if job["spec"].get("completionMode") != "Indexed":
                    fail(f"{where}: distributed (MASTER_ADDR) but completionMode is not Indexed")
                completions = job["spec"].get("completions")
                if job["spec"].get("parallelism") != completions or env.get("WORLD_SIZE") != str(completions):
                    fail(f"{where}: completions {completions}, parallelism {job['spec'].get('parallelism')} and "
                         f"WORLD_SIZE {env.get('WORLD_SIZE')} differ")
                rank = [e for e in c.get("env", []) if e["name"] == "RANK"]
                ref = rank[0].get("valueFrom", {}).get("fieldRef", {}).get("fieldPath", "") if rank else ""
                if "batch.kubernetes.io/job-completion-index" not in ref:
                    fail(f"{where}: RANK does not come from the completion index ({ref!r})")
                subdomain = pod.get("subdomain")
                svc = [s for s in services if s["metadata"]["name"] == subdomain]
                if not svc:
                    fail(f"{where}: subdomain {subdomain!r} names no Service in the render")
                else:
                    s = svc[0]
                    if s["spec"].get("clusterIP") != "None":
                        fail(f"{name}: Service/{subdomain} for the rendezvous is not headless")
                    if not matches(s["spec"].get("selector"), labels):
                        fail(f"{name}: Service/{subdomain} does not select the Job's pods")
                    if not any(str(p["port"]) == env.get("MASTER_PORT") for p in s["spec"]["ports"]):
                        fail(f"{name}: Service/{subdomain} has no port MASTER_PORT {env.get('MASTER_PORT')}")
                master = env.get("MASTER_ADDR", "")
                ns = job["metadata"].get("namespace")
                allowed = {f"{job['metadata']['name']}-0.{subdomain}", f"{job['metadata']['name']}-0.{subdomain}.{ns}.svc",
                           f"{job['metadata']['name']}-0.{subdomain}.{ns}.svc.cluster.local"}
                if master not in allowed:
                    fail(f"{where}: MASTER_ADDR {master!r} is not pod 0 under the headless Service "
                         f"({sorted(allowed)[0]})")
                if not env.get("MASTER_PORT", "").isdigit():
                    fail(f"{where}: MASTER_PORT is not a port number")

if serving_overlays == 0:
    fail("no overlay renders a scat-serve Deployment")
if not any(j["spec"].get("completionMode") == "Indexed" for docs in rendered.values() for j in docs
           if j.get("kind") == "Job"):
    fail("no overlay renders the Indexed Job for distributed training")
if not any(j["spec"].get("completionMode", "NonIndexed") == "NonIndexed" for docs in rendered.values() for j in docs
           if j.get("kind") == "Job"):
    fail("no overlay renders the single-process training Job")

for p in problems:
    print(p)
print(f"k8s: {len(rendered)} kustomizations rendered, {objects_checked} objects, {serving_overlays} scat-serve "
      f"Deployments checked; health services {sorted(health_services)}; {len(problems)} problem(s)")
sys.exit(1 if problems else 0)
