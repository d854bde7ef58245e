# A ServiceMonitor for clusters with the Prometheus Operator (it needs the operator's
# monitoring.coreos.com/v1 CRD, so it is not in the base). Add to any serving overlay:
#   components:
#     - ../../components/service-monitor
# (overlays/production-operator does). Your Prometheus resource's serviceMonitorSelector must
# match its labels: add the label it selects on (kube-prometheus-stack: release=<its release>).
apiVersion: kustomize.config.k8s.io/v1alpha1
kind: Component
resources:
  - servicemonitor.yaml
