#!/usr/bin/env bash
# The monitoring stack for real, without containers: a real scat-serve (the default model, the
# live probe on real canary frames) scraped by a real Prometheus (Debian's `prometheus`) that
# loads deploy/prometheus/rules/scatdepth.yml, on loopback only. It sends a few frames, waits
# until Prometheus has the recording rules' series and until the probe alert fires, prints
# what it saw, and stops both. From the repository root, after the build:
#
#   deploy/prometheus/run-local.sh [MRR_THRESHOLD]
#
# MRR_THRESHOLD (default 0.75, the rule's own) is the ScatDepthProbeLowMrr threshold in a
# copy of the rules: raise it above the model's probe mRR to see the alert fire. Exit 0 when
# the alert fired (or, with the rule's own threshold, when the probe mRR is above it and the
# alert stayed silent), 1 otherwise. Bounded: every wait gives up after 180 s.
set -euo pipefail
cd "$(dirname "$0")/../.."

BIN=${BIN:-build/bin}
THRESHOLD=${1:-0.75}
WORK=$(mktemp -d)
GRPC_PORT=${GRPC_PORT:-50161}
METRICS_PORT=${METRICS_PORT:-19161}
PROM_PORT=${PROM_PORT:-19162}
trap 'kill $SERVE_PID $PROM_PID 2>/dev/null || true; wait 2>/dev/null || true; rm -rf "$WORK"' EXIT
SERVE_PID=""; PROM_PID=""

# Canary frames: the real KITTI clip's first two frames when ../shared is there, else two
# TinyCity frames.
mkdir -p "$WORK/canaries"
CLIP=../shared/data/kitti_raw_clip/2011_09_26/2011_09_26_drive_clip_sync/image_02/data
if [ -d "$CLIP" ]; then
  cp "$CLIP/0000000000.png" "$CLIP/0000000010.png" "$WORK/canaries/"
else
  "$BIN/scat-synth" --output "$WORK/tc" --sequences 1 --frames 3 --width 640 --height 192 --no-stereo >/dev/null
  find "$WORK/tc" -path '*image_02/data/*.png' | sort | head -n2 | while read -r f; do cp "$f" "$WORK/canaries/"; done
fi
cat > "$WORK/serve.yaml" <<EOF
probe: { interval_seconds: 5, canary_dir: "$WORK/canaries", corruptions: [gaussian_noise, snow, fog], severities: [3, 5] }
EOF
"$BIN/scat-serve" --model models/default.ckpt --host 127.0.0.1 --port "$GRPC_PORT" --metrics-host 127.0.0.1 \
  --metrics-port "$METRICS_PORT" --config "$WORK/serve.yaml" > "$WORK/serve.log" 2>&1 &
SERVE_PID=$!

# Prometheus: the repository's rules, the probe threshold set to $THRESHOLD in a copy.
mkdir -p "$WORK/rules"
sed "s/scat_probe_mrr_ratio < 0.75 and/scat_probe_mrr_ratio < $THRESHOLD and/" deploy/prometheus/rules/scatdepth.yml \
  > "$WORK/rules/scatdepth.yml"
cat > "$WORK/prometheus.yml" <<EOF
global: { scrape_interval: 2s, evaluation_interval: 2s }
rule_files: ["$WORK/rules/scatdepth.yml"]
scrape_configs:
  - job_name: scatdepth
    static_configs: [{ targets: ["127.0.0.1:$METRICS_PORT"] }]
EOF
promtool check config "$WORK/prometheus.yml" >/dev/null
prometheus --config.file="$WORK/prometheus.yml" --storage.tsdb.path="$WORK/tsdb" \
  --web.listen-address="127.0.0.1:$PROM_PORT" > "$WORK/prometheus.log" 2>&1 &
PROM_PID=$!

wait_for() {  # wait_for DESCRIPTION COMMAND...: retry for up to 180 s
  local what=$1; shift
  for _ in $(seq 1 180); do
    if "$@" > /dev/null 2>&1; then return 0; fi
    sleep 1
  done
  echo "run-local.sh: gave up waiting for $what" >&2
  tail -n 20 "$WORK/serve.log" "$WORK/prometheus.log" >&2
  return 1
}
query() { /usr/bin/python3 - "$PROM_PORT" "$1" <<'EOF'
import json, sys, urllib.parse, urllib.request
port, q = sys.argv[1], sys.argv[2]
r = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/api/v1/query?query=" + urllib.parse.quote(q), timeout=5))
res = r["data"]["result"]
for s in res:
    labels = ",".join(f'{k}="{v}"' for k, v in sorted(s["metric"].items()) if k != "__name__")
    print(f'  {q} {{{labels}}} = {s["value"][1]}')
sys.exit(0 if res else 1)
EOF
}
alert_state() { /usr/bin/python3 - "$PROM_PORT" "$1" <<'EOF'
import json, sys, urllib.request
port, name = sys.argv[1], sys.argv[2]
alerts = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/api/v1/alerts", timeout=5))["data"]["alerts"]
firing = [a for a in alerts if a["labels"]["alertname"] == name and a["state"] == "firing"]
for a in firing:
    print(f'  FIRING {name}: {a["annotations"]["summary"]} (value {a["value"]}, since {a["activeAt"]})')
sys.exit(0 if firing else 1)
EOF
}

wait_for "scat-serve ready" "$BIN/scat-client" health --server "127.0.0.1:$GRPC_PORT"
echo "run-local.sh: scat-serve ready on 127.0.0.1:$GRPC_PORT, metrics on :$METRICS_PORT"
# Frames after the first scrapes, so that the request counters visibly increase in a window.
wait_for "Prometheus to scrape scat-serve" query 'up{job="scatdepth"} == 1'
for _ in 1 2 3; do
  "$BIN/scat-client" estimate --server "127.0.0.1:$GRPC_PORT" --input "$WORK/canaries" --output "$WORK/served" > /dev/null
  sleep 3
done
wait_for "the first probe result in Prometheus" query 'scat_probe_mrr_ratio > 0'
wait_for "the request rate recording rule" query 'scat:requests:rate5m > 0'
echo "run-local.sh: Prometheus on 127.0.0.1:$PROM_PORT scrapes it; series:"
query 'scat_server_ready'
query 'scat_probe_mrr_ratio'
query 'scat_probe_rr_ratio'
query 'scat:requests:rate5m'
query 'scat:request_duration_seconds:p99_5m' || true
MRR=$(query 'scat_probe_mrr_ratio' | awk '{print $NF}' | head -n1)
if /usr/bin/python3 -c "import sys; sys.exit(0 if float('$MRR') < float('$THRESHOLD') else 1)"; then
  wait_for "ScatDepthProbeLowMrr to fire (mRR $MRR < $THRESHOLD)" alert_state ScatDepthProbeLowMrr
  alert_state ScatDepthProbeLowMrr
  echo "run-local.sh: the probe alert fired (mRR $MRR below $THRESHOLD)"
else
  sleep 6
  if alert_state ScatDepthProbeLowMrr; then echo "run-local.sh: the alert fired although mRR $MRR >= $THRESHOLD" >&2; exit 1; fi
  echo "run-local.sh: mRR $MRR >= $THRESHOLD: ScatDepthProbeLowMrr silent, as it should be"
fi
