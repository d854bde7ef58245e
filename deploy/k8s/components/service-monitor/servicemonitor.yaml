# Scrapes /metrics on the `metrics` port of every endpoint of the Service scat-serve-metrics.
# The operator adds namespace, pod and service labels to the series, which the
# prometheus-adapter rule (deploy/k8s/prometheus-adapter) needs.
apiVersion: monitoring.coreos.com/v1
kind: ServiceMonitor
metadata:
  name: scat-serve
  labels:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: serve-metrics
spec:
  selector:
    matchLabels:
      app.kubernetes.io/name: scatdepth
      app.kubernetes.io/component: serve-metrics
  endpoints:
    - port: metrics
      path: /metrics
      interval: 15s
      scheme: http
