# Recording and alerting rules for scat-serve (metric names: docs/server.md, "Metrics").
# Thresholds are the defaults an operator starts from; each alert's annotation says what
# to look at. Checked and unit-tested in CI: `promtool check rules` and
# `promtool test rules deploy/prometheus/tests/scatdepth_test.yml`.
groups:
  - name: scatdepth.recording
    rules:
      # Finished RPCs per second, by method.
      - record: scat:requests:rate5m
        expr: sum by (job, method) (rate(scat_requests_total[5m]))
      # Share of Estimate/EstimateStream RPCs that failed on the server's side (overload,
      # internal errors, deadlines, not ready); client mistakes (INVALID_ARGUMENT,
      # UNAUTHENTICATED, NOT_FOUND) are not counted.
      - record: scat:server_errors:ratio_rate5m
        expr: |
          sum by (job) (rate(scat_requests_total{method=~"Estimate|EstimateStream",code=~"INTERNAL|UNAVAILABLE|DEADLINE_EXCEEDED|RESOURCE_EXHAUSTED|UNKNOWN|DATA_LOSS"}[5m]))
            /
          sum by (job) (rate(scat_requests_total{method=~"Estimate|EstimateStream"}[5m]))
      - record: scat:request_duration_seconds:p50_5m
        expr: histogram_quantile(0.50, sum by (job, method, le) (rate(scat_request_duration_seconds_bucket[5m])))
      - record: scat:request_duration_seconds:p99_5m
        expr: histogram_quantile(0.99, sum by (job, method, le) (rate(scat_request_duration_seconds_bucket[5m])))
      - record: scat:queue_duration_seconds:p99_5m
        expr: histogram_quantile(0.99, sum by (job, le) (rate(scat_queue_duration_seconds_bucket[5m])))
      # Mean frames per forward pass.
      - record: scat:batch_size:mean_5m
        expr: sum by (job) (rate(scat_batch_size_sum[5m])) / sum by (job) (rate(scat_batch_size_count[5m]))
      # Frames waiting for the live (camera) queue.
      - record: scat:queue_depth:live
        expr: sum by (job, instance) (scat_queue_depth{priority="live"})

  - name: scatdepth.alerts
    rules:
      - alert: ScatDepthDown
        expr: up{job="scatdepth"} == 0
        for: 1m
        labels: {severity: critical}
        annotations:
          summary: "scat-serve {{ $labels.instance }} cannot be scraped"
          description: "Prometheus has not reached /metrics for a minute: the process is down or its metrics port is blocked."
      - alert: ScatDepthNotReady
        expr: scat_server_ready == 0
        for: 2m
        labels: {severity: critical}
        annotations:
          summary: "scat-serve {{ $labels.instance }} is not ready"
          description: "No model is serving (startup, a failed load, or draining) for 2 minutes; see the server log for the model load error."
      - alert: ScatDepthHighLatency
        expr: scat:request_duration_seconds:p99_5m{method="Estimate"} > 0.5
        for: 5m
        labels: {severity: warning}
        annotations:
          summary: "Estimate p99 latency {{ $value | humanizeDuration }} on {{ $labels.instance }}"
          description: "Above the 0.5 s budget for 5 minutes: the server is saturated (see scat:queue_depth:live and scat:batch_size:mean_5m) or the host is short of CPU."
      - alert: ScatDepthHighErrorRatio
        expr: scat:server_errors:ratio_rate5m > 0.05
        for: 5m
        labels: {severity: warning}
        annotations:
          summary: "{{ $value | humanizePercentage }} of depth requests fail on the server"
          description: "More than 5 % of Estimate/EstimateStream RPCs ended INTERNAL, UNAVAILABLE, DEADLINE_EXCEEDED or RESOURCE_EXHAUSTED for 5 minutes; scat_requests_total by code says which."
      - alert: ScatDepthQueueSaturated
        # The default batching.max_queue_size is 64; 48 is three quarters of it.
        expr: scat:queue_depth:live > 48
        for: 2m
        labels: {severity: warning}
        annotations:
          summary: "{{ $value }} frames waiting on {{ $labels.instance }}"
          description: "The live queue has stayed above 3/4 of its capacity for 2 minutes: frames beyond it are refused with RESOURCE_EXHAUSTED. Add replicas or capacity."
      - alert: ScatDepthProbeLowMrr
        expr: scat_probe_mrr_ratio < 0.75 and scat_probe_last_success_timestamp_seconds > 0
        for: 0m
        labels: {severity: warning}
        annotations:
          summary: "Live robustness probe mRR {{ $value | humanizePercentage }} on {{ $labels.instance }}"
          description: "The served model keeps less than 75 % of its clean accuracy under the probe's corruptions (scat_probe_rr_ratio by corruption says which); a model change may have made it brittle."
      - alert: ScatDepthProbeStale
        expr: (time() - scat_probe_last_success_timestamp_seconds > 7200) and on (job, instance) scat_server_ready == 1
        for: 10m
        labels: {severity: warning}
        annotations:
          summary: "No successful live probe for over 2 hours on {{ $labels.instance }}"
          description: "The probe is failing (scat_probe_runs_total by result) or starved by load, or was never configured (probe.canary_dir); its last success is {{ $value | humanizeDuration }} ago."
