# scat-serve with a ready Prometheus (scrape config, recording and alerting rules) and
# Grafana (provisioned data source and dashboard). From the repository root:
#
#   docker compose -f deploy/compose/compose.yaml up --build      (or podman-compose)
#
# gRPC on localhost:50051, metrics on :9090, Prometheus on :9091, Grafana on :3000
# (anonymous viewer; admin / admin to edit).
name: scatdepth

services:
  scat-serve:
    build:
      context: ../..
      dockerfile: deploy/docker/Dockerfile
      target: serve
    image: scatdepth-serve:latest
    read_only: true
    tmpfs: [/tmp]
    environment:
      # The live robustness probe on the canary frames mounted below; every 10 minutes.
      SCAT_EXTRA_ARGS: "--probe-interval-seconds 600 --probe-canary-dir /canaries --probe-min-mrr 75"
    volumes:
      - ./canaries:/canaries:ro
    ports:
      - "50051:50051"
      - "9090:9090"
    stop_signal: SIGTERM
    stop_grace_period: 40s
    restart: unless-stopped

  prometheus:
    image: docker.io/prom/prometheus:v2.42.0
    command:
      - --config.file=/etc/prometheus/prometheus.yml
      - --storage.tsdb.retention.time=7d
    volumes:
      - ../prometheus/prometheus.yml:/etc/prometheus/prometheus.yml:ro
      - ../prometheus/rules:/etc/prometheus/rules:ro
    ports:
      - "9091:9090"
    depends_on: [scat-serve]
    restart: unless-stopped

  grafana:
    image: docker.io/grafana/grafana-oss:9.5.2
    environment:
      GF_AUTH_ANONYMOUS_ENABLED: "true"
      GF_AUTH_ANONYMOUS_ORG_ROLE: Viewer
    volumes:
      - ./grafana/provisioning:/etc/grafana/provisioning:ro
      - ./grafana/dashboards:/var/lib/grafana/dashboards:ro
    ports:
      - "3000:3000"
    depends_on: [prometheus]
    restart: unless-stopped
