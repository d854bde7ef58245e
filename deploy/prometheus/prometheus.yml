# Prometheus configuration for scatdepth: scrapes scat-serve's /metrics and loads the
# recording and alerting rules beside this file. Used as it is by deploy/compose (the
# service name `scat-serve`, metrics port 9090) and as the model for a Kubernetes scrape
# config (deploy/k8s annotates the metrics Service instead).
global:
  scrape_interval: 15s
  evaluation_interval: 15s

rule_files:
  - rules/scatdepth.yml

scrape_configs:
  - job_name: scatdepth
    metrics_path: /metrics
    static_configs:
      - targets: ["scat-serve:9090"]
