#!/usr/bin/env bash
# Schema check of every kustomization under deploy/k8s (overlays/* and prometheus-adapter):
# renders each with `kubectl kustomize` and validates every object against the Kubernetes
# OpenAPI schemas bundled in the npm package kubernetes-models (validate-schemas.mjs), offline.
#
#   deploy/k8s/validate-schemas.sh --install   # once: npm install into the cache folder below
#   deploy/k8s/validate-schemas.sh             # validate (no network)
#
# The packages live in $SCAT_K8S_VALIDATOR_DIR (default ~/.cache/scatdepth/k8s-validator),
# not in the repository. Without them, node or kubectl this prints SKIP and exits 77 (the
# ctest test deploy_k8s_schemas counts that as skipped); 1 when an object is invalid.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dir=${SCAT_K8S_VALIDATOR_DIR:-${XDG_CACHE_HOME:-${HOME:-/nonexistent}/.cache}/scatdepth/k8s-validator}
packages=(kubernetes-models@5.1.0 @kubernetes-models/prometheus-operator@6.0.0 yaml@2.9.1)

if [ "${1:-}" = --install ]; then
  mkdir -p "$dir"
  npm install --prefix "$dir" --no-audit --no-fund --no-save "${packages[@]}"
fi
for tool in node kubectl; do
  if ! command -v "$tool" >/dev/null; then
    echo "SKIP: $tool not found (the schema check needs node and kubectl)"; exit 77
  fi
done
if [ ! -d "$dir/node_modules/kubernetes-models" ] || [ ! -d "$dir/node_modules/@kubernetes-models/prometheus-operator" ] \
   || [ ! -d "$dir/node_modules/yaml" ]; then
  echo "SKIP: the schema packages are not installed in $dir (run $0 --install once; it needs the npm registry)"
  exit 77
fi

status=0
for k in "$here"/overlays/*/kustomization.yaml "$here"/prometheus-adapter/kustomization.yaml; do
  d=$(dirname "$k")
  name=${d#"$here"/}
  rendered=$(kubectl kustomize "$d") || { echo "$name: kubectl kustomize failed"; status=1; continue; }
  printf '%s\n' "$rendered" | node "$here/validate-schemas.mjs" "$dir" "$name" || status=1
done
exit $status
