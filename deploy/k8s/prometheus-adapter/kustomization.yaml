# The prometheus-adapter rule that serves scat_queue_depth_live (the live queue depth of
# each scat-serve pod) on the custom metrics API, for the production overlay's HPA. It goes
# where prometheus-adapter runs (here: namespace monitoring, ConfigMap prometheus-adapter,
# key config.yaml, as the prometheus-community Helm chart names them; with that chart put the
# rule under `rules.custom` in its values instead). This replaces the adapter's rules: merge
# it into an existing config rather than applying it over one.
#   kubectl apply -k deploy/k8s/prometheus-adapter
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: monitoring
resources:
  - configmap.yaml
