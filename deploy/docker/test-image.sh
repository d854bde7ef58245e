#!/usr/bin/env bash
# Builds the serve image, runs it, and checks it from the host for real: readiness through
# grpc.health.v1 (scat-client health), real frames through scat-client estimate, /metrics,
# and a clean drain on SIGTERM (exit 0 within the grace time). Prints the image sizes, the
# build time and the start-to-ready time. Too slow for CI (a full build inside the image);
# run it by hand from the repository root, after the host build (scat-client comes from it):
#
#   deploy/docker/test-image.sh
#
# With podman (Debian's podman + runc). When the base image is not there and no registry can
# be reached, it is made locally: debootstrap --variant=minbase bookworm, then podman import.
# The host's ccache is mounted into the build (SCAT_IMAGE_CCACHE=0 turns that off), so a
# warm cache makes the compile steps hits. Exit 0 when every check passed.
set -euo pipefail
cd "$(dirname "$0")/../.."

BIN=${BIN:-build/bin}
export CONTAINERS_CONF=${CONTAINERS_CONF:-$PWD/deploy/docker/containers.conf}
BASE=${BASE_IMAGE:-localhost/debian:bookworm-minbase}
TAG=${TAG:-localhost/scatdepth-serve:test}
GRPC_PORT=${GRPC_PORT:-50171}
METRICS_PORT=${METRICS_PORT:-19171}
NAME=scatdepth-test-$$
PODMAN=(podman)
[ -n "${PODMAN_STORAGE_DRIVER:-}" ] && PODMAN+=(--storage-driver "$PODMAN_STORAGE_DRIVER")
WORK=$(mktemp -d)
trap '"${PODMAN[@]}" rm -f "$NAME" >/dev/null 2>&1 || true; rm -rf "$WORK"' EXIT
fail() { echo "test-image.sh: FAIL: $*" >&2; "${PODMAN[@]}" logs "$NAME" 2>&1 | tail -n 30 >&2 || true; exit 1; }
now() { date +%s.%N; }
secs() { /usr/bin/python3 -c "print(f'{$2 - $1:.1f}')"; }

[ -x "$BIN/scat-client" ] || fail "build the host first ($BIN/scat-client is missing)"

# 1. The base image.
if ! "${PODMAN[@]}" image exists "$BASE"; then
  echo "test-image.sh: no $BASE: making it with debootstrap (minbase bookworm)"
  t0=$(now)
  debootstrap --variant=minbase bookworm "$WORK/rootfs" http://deb.debian.org/debian > "$WORK/debootstrap.log" 2>&1 ||
    { tail -n 20 "$WORK/debootstrap.log"; fail "debootstrap"; }
  tar -C "$WORK/rootfs" -c . | "${PODMAN[@]}" import - "$BASE" > /dev/null
  rm -rf "$WORK/rootfs"
  echo "test-image.sh: base image made in $(secs "$t0" "$(now)") s"
fi

# 2. Build the builder and the serve target (the builder tagged too, to measure its size).
CCACHE_ARGS=()
if [ "${SCAT_IMAGE_CCACHE:-1}" = 1 ] && [ -d "$HOME/.cache/ccache" ]; then
  CCACHE_ARGS=(--volume "$HOME/.cache/ccache:/root/.cache/ccache")
fi
t0=$(now)
"${PODMAN[@]}" build --network host --build-arg BASE_IMAGE="$BASE" "${CCACHE_ARGS[@]}" -f deploy/docker/Dockerfile \
  --target builder -t localhost/scatdepth-builder:test . > "$WORK/build-builder.log" 2>&1 ||
  { tail -n 30 "$WORK/build-builder.log"; fail "podman build --target builder"; }
t1=$(now)
"${PODMAN[@]}" build --network host --build-arg BASE_IMAGE="$BASE" "${CCACHE_ARGS[@]}" -f deploy/docker/Dockerfile \
  --target serve --format docker -t "$TAG" . > "$WORK/build-serve.log" 2>&1 ||
  { tail -n 30 "$WORK/build-serve.log"; fail "podman build --target serve"; }
t2=$(now)
size() { "${PODMAN[@]}" image inspect --format '{{.Size}}' "$1" | awk '{printf "%.0f MB", $1 / 1e6}'; }
echo "test-image.sh: builder built in $(secs "$t0" "$t1") s, serve in $(secs "$t1" "$t2") s more"
echo "test-image.sh: image sizes: builder $(size localhost/scatdepth-builder:test), serve $(size "$TAG")"
# The runtime image has no compiler and no -dev packages.
"${PODMAN[@]}" run --rm --network host --entrypoint /bin/sh "$TAG" -c \
  'if command -v c++ || command -v cmake || dpkg -l | grep -q -- "-dev "; then exit 1; fi' > /dev/null ||
  fail "the serve image holds a compiler or -dev packages"

# 3. Run it: read-only root, non-root user, the host network on loopback ports.
t0=$(now)
"${PODMAN[@]}" run -d --name "$NAME" --network host --read-only --tmpfs /tmp \
  -e SCAT_PORT="$GRPC_PORT" -e SCAT_METRICS_PORT="$METRICS_PORT" "$TAG" > /dev/null || fail "podman run"
for _ in $(seq 1 180); do
  "$BIN/scat-client" health --server "127.0.0.1:$GRPC_PORT" > /dev/null 2>&1 && break
  sleep 1
done
"$BIN/scat-client" health --server "127.0.0.1:$GRPC_PORT" > /dev/null 2>&1 || fail "not ready within 180 s"
echo "test-image.sh: ready $(secs "$t0" "$(now)") s after podman run"
[ "$("${PODMAN[@]}" exec "$NAME" id -u)" != 0 ] || fail "the server runs as root"

# 4. Real frames from the host.
FRAMES=../shared/data/kitti_raw_clip/2011_09_26/2011_09_26_drive_clip_sync/image_02/data
if [ -d "$FRAMES" ]; then
  mkdir -p "$WORK/in" && cp "$FRAMES/0000000000.png" "$FRAMES/0000000005.png" "$WORK/in/"
else
  "$BIN/scat-synth" --output "$WORK/tc" --sequences 1 --frames 3 --width 640 --height 192 --no-stereo > /dev/null
  mkdir -p "$WORK/in" && find "$WORK/tc" -path '*image_02/data/*.png' | head -n 2 | while read -r f; do cp "$f" "$WORK/in/"; done
fi
"$BIN/scat-client" estimate --server "127.0.0.1:$GRPC_PORT" --input "$WORK/in" --output "$WORK/out" > "$WORK/estimate.log" 2>&1 ||
  { cat "$WORK/estimate.log"; fail "scat-client estimate"; }
n=$(find "$WORK/out" -name '*_depth.png' | wc -l)
[ "$n" = 2 ] || fail "expected 2 depth maps, got $n"
echo "test-image.sh: 2 real frames served: $(ls "$WORK/out" | tr '\n' ' ')"

# 5. /metrics from the host.
/usr/bin/python3 - "$METRICS_PORT" <<'PY' || fail "/metrics"
import sys, urllib.request
text = urllib.request.urlopen(f"http://127.0.0.1:{sys.argv[1]}/metrics", timeout=5).read().decode()
need = ['scat_server_ready 1', 'scat_requests_total{code="OK",method="Estimate"} 2']
missing = [n for n in need if n not in text]
print("test-image.sh: /metrics " + ("has " + ", ".join(need) if not missing else "lacks " + ", ".join(missing)))
sys.exit(1 if missing else 0)
PY

# 6. SIGTERM (the image's STOPSIGNAL): a clean drain, exit 0 within the grace time.
t0=$(now)
"${PODMAN[@]}" stop --time 30 "$NAME" > /dev/null
code=$("${PODMAN[@]}" inspect --format '{{.State.ExitCode}}' "$NAME")
echo "test-image.sh: stopped in $(secs "$t0" "$(now)") s, exit code $code"
[ "$code" = 0 ] || fail "exit code $code after SIGTERM"
"${PODMAN[@]}" logs "$NAME" 2>&1 | grep -q "event=stopped" || fail "no event=stopped in the log"
echo "test-image.sh: PASS"
