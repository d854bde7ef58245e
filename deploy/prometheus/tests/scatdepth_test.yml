# Unit tests of deploy/prometheus/rules/scatdepth.yml with synthetic series:
#   promtool test rules deploy/prometheus/tests/scatdepth_test.yml
# Each alert is shown to fire past its threshold and duration, and to stay silent below it.
rule_files:
  - ../rules/scatdepth.yml

evaluation_interval: 1m

tests:
  # Error ratio: 10 of 100 requests a minute fail INTERNAL (10 %) on one instance, 1 in 100
  # (1 %) on the other; client errors (INVALID_ARGUMENT) do not count.
  - interval: 1m
    input_series:
      - series: 'scat_requests_total{job="scatdepth",instance="a",method="Estimate",code="OK"}'
        values: '0+90x20'
      - series: 'scat_requests_total{job="scatdepth",instance="a",method="Estimate",code="INTERNAL"}'
        values: '0+10x20'
      - series: 'scat_requests_total{job="other",instance="b",method="Estimate",code="OK"}'
        values: '0+94x20'
      - series: 'scat_requests_total{job="other",instance="b",method="Estimate",code="RESOURCE_EXHAUSTED"}'
        values: '0+1x20'
      - series: 'scat_requests_total{job="other",instance="b",method="Estimate",code="INVALID_ARGUMENT"}'
        values: '0+5x20'
    promql_expr_test:
      - expr: scat:server_errors:ratio_rate5m{job="scatdepth"}
        eval_time: 10m
        exp_samples:
          - labels: 'scat:server_errors:ratio_rate5m{job="scatdepth"}'
            value: 0.1
      - expr: count(0.0099 < scat:server_errors:ratio_rate5m{job="other"} < 0.0101)
        eval_time: 10m
        exp_samples:
          - labels: '{}'
            value: 1
    alert_rule_test:
      - alertname: ScatDepthHighErrorRatio
        eval_time: 4m
        exp_alerts: []
      - alertname: ScatDepthHighErrorRatio
        eval_time: 12m
        exp_alerts:
          - exp_labels: {severity: warning, job: scatdepth}
            exp_annotations:
              summary: "10% of depth requests fail on the server"
              description: "More than 5 % of Estimate/EstimateStream RPCs ended INTERNAL, UNAVAILABLE, DEADLINE_EXCEEDED or RESOURCE_EXHAUSTED for 5 minutes; scat_requests_total by code says which."

  # Latency: all requests in the (0.8192, 1.6384] s bucket -> p99 above 0.5 s; Stream fast.
  - interval: 1m
    input_series:
      - series: 'scat_request_duration_seconds_bucket{job="scatdepth",instance="a",method="Estimate",le="0.4096"}'
        values: '0x20'
      - series: 'scat_request_duration_seconds_bucket{job="scatdepth",instance="a",method="Estimate",le="0.8192"}'
        values: '0x20'
      - series: 'scat_request_duration_seconds_bucket{job="scatdepth",instance="a",method="Estimate",le="1.6384"}'
        values: '0+60x20'
      - series: 'scat_request_duration_seconds_bucket{job="scatdepth",instance="a",method="Estimate",le="+Inf"}'
        values: '0+60x20'
      - series: 'scat_request_duration_seconds_bucket{job="scatdepth",instance="a",method="EstimateStream",le="0.0512"}'
        values: '0+60x20'
      - series: 'scat_request_duration_seconds_bucket{job="scatdepth",instance="a",method="EstimateStream",le="+Inf"}'
        values: '0+60x20'
    alert_rule_test:
      - alertname: ScatDepthHighLatency
        eval_time: 4m
        exp_alerts: []
      - alertname: ScatDepthHighLatency
        eval_time: 12m
        exp_alerts:
          - exp_labels: {severity: warning, job: scatdepth, method: Estimate}
            exp_annotations:
              summary: "Estimate p99 latency 1.63s on "
              description: "Above the 0.5 s budget for 5 minutes: the server is saturated (see scat:queue_depth:live and scat:batch_size:mean_5m) or the host is short of CPU."

  # Queue: 60 frames waiting for 3 minutes fires; 40 does not; the probe queue is not counted.
  - interval: 1m
    input_series:
      - series: 'scat_queue_depth{job="scatdepth",instance="a",priority="live"}'
        values: '60x10'
      - series: 'scat_queue_depth{job="scatdepth",instance="b",priority="live"}'
        values: '40x10'
      - series: 'scat_queue_depth{job="scatdepth",instance="b",priority="probe"}'
        values: '40x10'
    alert_rule_test:
      - alertname: ScatDepthQueueSaturated
        eval_time: 1m
        exp_alerts: []
      - alertname: ScatDepthQueueSaturated
        eval_time: 3m
        exp_alerts:
          - exp_labels: {severity: warning, job: scatdepth, instance: a}
            exp_annotations:
              summary: "60 frames waiting on a"
              description: "The live queue has stayed above 3/4 of its capacity for 2 minutes: frames beyond it are refused with RESOURCE_EXHAUSTED. Add replicas or capacity."

  # Readiness and scrape: not ready for 3 minutes fires NotReady; a failed scrape fires Down.
  - interval: 1m
    input_series:
      - series: 'scat_server_ready{job="scatdepth",instance="a"}'
        values: '1 1 0 0 0 0 0'
      - series: 'up{job="scatdepth",instance="a"}'
        values: '1 1 1 0 0 0 0'
    alert_rule_test:
      - alertname: ScatDepthNotReady
        eval_time: 3m
        exp_alerts: []
      - alertname: ScatDepthNotReady
        eval_time: 5m
        exp_alerts:
          - exp_labels: {severity: critical, job: scatdepth, instance: a}
            exp_annotations:
              summary: "scat-serve a is not ready"
              description: "No model is serving (startup, a failed load, or draining) for 2 minutes; see the server log for the model load error."
      - alertname: ScatDepthDown
        eval_time: 5m
        exp_alerts:
          - exp_labels: {severity: critical, job: scatdepth, instance: a}
            exp_annotations:
              summary: "scat-serve a cannot be scraped"
              description: "Prometheus has not reached /metrics for a minute: the process is down or its metrics port is blocked."

  # Probe: mRR 0.9 then 0.6 -> fires at once when it drops; no run yet (timestamp 0) -> silent
  # even with a 0 gauge; a success 3 hours old on a ready server -> stale.
  - interval: 1m
    input_series:
      - series: 'scat_probe_mrr_ratio{job="scatdepth",instance="a"}'
        values: '0.9 0.9 0.6 0.6'
      - series: 'scat_probe_last_success_timestamp_seconds{job="scatdepth",instance="a"}'
        values: '60 60 120 120'
      - series: 'scat_probe_mrr_ratio{job="scatdepth",instance="b"}'
        values: '0 0 0 0'
      - series: 'scat_probe_last_success_timestamp_seconds{job="scatdepth",instance="b"}'
        values: '0 0 0 0'
    alert_rule_test:
      - alertname: ScatDepthProbeLowMrr
        eval_time: 1m
        exp_alerts: []
      - alertname: ScatDepthProbeLowMrr
        eval_time: 2m
        exp_alerts:
          - exp_labels: {severity: warning, job: scatdepth, instance: a}
            exp_annotations:
              summary: "Live robustness probe mRR 60% on a"
              description: "The served model keeps less than 75 % of its clean accuracy under the probe's corruptions (scat_probe_rr_ratio by corruption says which); a model change may have made it brittle."
  - interval: 1m
    input_series:
      - series: 'scat_server_ready{job="scatdepth",instance="a"}'
        values: '1x250'
      - series: 'scat_probe_last_success_timestamp_seconds{job="scatdepth",instance="a"}'
        values: '600x250'
    alert_rule_test:
      - alertname: ScatDepthProbeStale
        eval_time: 60m
        exp_alerts: []
      - alertname: ScatDepthProbeStale
        eval_time: 200m
        exp_alerts:
          - exp_labels: {severity: warning, job: scatdepth, instance: a}
            exp_annotations:
              summary: "No successful live probe for over 2 hours on a"
              description: "The probe is failing (scat_probe_runs_total by result) or starved by load, or was never configured (probe.canary_dir); its last success is 3h 10m 0s ago."
