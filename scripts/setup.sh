#!/usr/bin/env bash
# Installs every Debian package scatdepth needs to build, test and run.
# Idempotent: packages already present are not touched; run as root on Debian 12.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git
  # model + numerics
  libtorch-dev libopenblas0-openmp
  # distributed training: the headers of the Gloo that LibTorch's c10d was built with
  libgloo-dev
  # images
  libopencv-dev
  # transport
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  prometheus-cpp-dev prometheus
  # libraries we use instead of writing our own
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev libyaml-cpp-dev libssl-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev openssl
  # python client and its tests
  python3 python3-grpcio python3-protobuf python3-numpy
  # the client as an installable wheel (built offline) and its virtual-environment test
  python3-pip python3-setuptools python3-wheel python3-venv
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "setup: installing ${#missing[@]} package(s): ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#PACKAGES[@]} packages present"
fi

# LibTorch links libblas.so.3 / liblapack.so.3: point them at OpenBLAS, not the reference BLAS
# (30x slower for sgemm on this class of machine).
for lib in libblas.so.3 liblapack.so.3; do
  alt="${lib}-x86_64-linux-gnu"
  target=$(update-alternatives --list "$alt" 2>/dev/null | grep -m1 openblas || true)
  if [ -n "$target" ]; then
    current=$(readlink -f "/etc/alternatives/$alt" 2>/dev/null || true)
    if [ "$current" != "$(readlink -f "$target")" ]; then
      ${SUDO:-} update-alternatives --set "$alt" "$target" >/dev/null
      echo "setup: $lib -> $target"
    fi
  fi
done

# buf (npm @bufbuild/buf): the generic gRPC client an operator would point at the server; the
# end-to-end test lists every method over server reflection with it. Optional: without npm or
# the registry the test skips that part and says so.
BUF_VERSION=1.76.0
if ! command -v buf >/dev/null 2>&1 || [ "$(buf --version 2>/dev/null)" != "$BUF_VERSION" ]; then
  if command -v npm >/dev/null 2>&1; then
    if ${SUDO:-} npm install -g --silent "@bufbuild/buf@$BUF_VERSION" >/dev/null 2>&1; then
      echo "setup: buf $BUF_VERSION installed (npm)"
    else
      echo "setup: warning: npm could not install @bufbuild/buf@$BUF_VERSION; the reflection e2e check will skip"
    fi
  else
    echo "setup: no npm: buf not installed; the reflection e2e check will skip"
  fi
fi
