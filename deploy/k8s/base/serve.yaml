# scat-serve configuration for Kubernetes, mounted from a ConfigMap as
# /etc/scatdepth/config/serve.yaml (SCAT_CONFIG). Every key is one scat-serve accepts
# (server/config/server_options.cc; docs/server.md, "Options"): an unknown key stops the
# server at start. The image's entry point passes --model, --host, --port, --metrics-host
# and --metrics-port, which override the same keys, so they are left out here; the
# production overlay adds --tls-cert/--tls-key/--auth-token-file as flags.
# deploy/tests/check_k8s.py checks these keys against the server's sources.
model:
  warmup_runs: 2
server:
  max_message_bytes: 67108864
  max_pixels: 16777216
  max_concurrent_streams: 100
  # Close each client connection after 5 minutes (GOAWAY) so that clients balancing over the
  # headless Service re-resolve and reach pods the HPA added since they connected.
  max_connection_age_seconds: 300
  stream_window: 4
  # SIGTERM: in-flight calls get this long; terminationGracePeriodSeconds must be longer
  # than the preStop sleep + drain_delay_seconds + this (check_k8s.py checks it).
  drain_grace_seconds: 30
  drain_delay_seconds: 0
  # 0 = OMP_NUM_THREADS, which the Deployment sets from the container's CPU limit.
  torch_threads: 0
batching:
  max_batch_size: 8
  max_queue_delay_us: 0
  max_queue_size: 64
  max_background_queue_size: 256
  inference_threads: 1
probe:
  interval_seconds: 0
