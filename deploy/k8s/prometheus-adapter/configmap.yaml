# scat_queue_depth (gauge, label priority = live | background | probe; server/metrics/
# metrics_reporter.cc) as the Pods metric scat_queue_depth_live: the frames of the live
# (camera) queue waiting in each pod, as the recording rule scat:queue_depth:live in
# deploy/prometheus/rules/scatdepth.yml. The series need namespace and pod labels, which the
# ServiceMonitor (components/service-monitor) and the usual kubernetes-service-endpoints
# scrape job both add.
apiVersion: v1
kind: ConfigMap
metadata:
  name: prometheus-adapter
  labels:
    app.kubernetes.io/name: prometheus-adapter
data:
  config.yaml: |
    rules:
      - seriesQuery: 'scat_queue_depth{namespace!="",pod!=""}'
        resources:
          overrides:
            namespace: {resource: "namespace"}
            pod: {resource: "pod"}
        name:
          matches: "^scat_queue_depth$"
          as: "scat_queue_depth_live"
        metricsQuery: 'sum(<<.Series>>{<<.LabelMatchers>>,priority="live"}) by (<<.GroupBy>>)'
