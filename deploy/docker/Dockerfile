# syntax=docker/dockerfile:1
# scatdepth container images (OCI; builds with `podman build` and `docker build`), from the
# repository root:
#
#   podman build -f deploy/docker/Dockerfile --target serve -t scatdepth-serve .
#   podman build -f deploy/docker/Dockerfile --target train -t scatdepth-train .
#
# builder: the same scripts/setup.sh and CMake build as CI, so CI keeps this recipe honest.
# serve:   scat-serve, scat-client and the default model on runtime libraries only (no -dev
#          packages, no compiler), non-root, read-only root filesystem friendly.
# train:   scat-train, scat-eval, scat-synth, scat-corrupt, scat-export, scat-calibrate,
#          scat-video-frames: the image an offline retraining job runs.
ARG BASE_IMAGE=docker.io/library/debian:bookworm-slim

FROM ${BASE_IMAGE} AS builder
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
COPY scripts/setup.sh scripts/setup.sh
RUN bash scripts/setup.sh && rm -rf /var/lib/apt/lists/*
COPY . .
# A ccache mounted at build time (test-image.sh) is the host's: compare compilers by content,
# since the same compiler package unpacked here has other file times.
ENV CCACHE_COMPILERCHECK=content
# The build folder inside the sources, as CI has it, so that a ccache mounted at build time
# (test-image.sh) hits on what the host has compiled.
RUN cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DSCAT_BUILD_TESTS=OFF -DSCAT_BUILD_BENCH=OFF \
 && cmake --build build -j "$(nproc)" \
      --target scat-serve scat-client scat-train scat-eval scat-synth scat-corrupt scat-export \
               scat-calibrate scat-video-frames scat-inspect

# Runtime libraries shared by both targets (what the binaries link, resolved by apt).
FROM ${BASE_IMAGE} AS runtime
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends \
      libtorch1.13 libopenblas0-openmp \
      libopencv-core406 libopencv-imgproc406 libopencv-imgcodecs406 libopencv-calib3d406 libopencv-videoio406 \
      libgrpc++1.51 libprotobuf32 libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 \
      libspdlog1.10 libfmt9 libyaml-cpp0.7 libssl3 ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && for lib in libblas.so.3 liblapack.so.3; do \
      t=$(update-alternatives --list "$lib-x86_64-linux-gnu" 2>/dev/null | grep -m1 openblas || true); \
      [ -n "$t" ] && update-alternatives --set "$lib-x86_64-linux-gnu" "$t" >/dev/null || true; \
    done \
 && useradd --system --uid 10001 --home-dir /nonexistent --shell /usr/sbin/nologin scat

FROM runtime AS serve
COPY --from=builder /src/build/bin/scat-serve /src/build/bin/scat-client /src/build/bin/scat-inspect /usr/local/bin/
COPY models/default.ckpt /models/default.ckpt
# Model and config are overridable: mount a volume on /models (or set SCAT_MODEL), and a YAML
# file as SCAT_CONFIG (flags below override it; docs/server.md lists every option).
ENV SCAT_MODEL=/models/default.ckpt \
    SCAT_CONFIG= \
    SCAT_PORT=50051 \
    SCAT_METRICS_PORT=9090 \
    SCAT_EXTRA_ARGS=
# 50051: gRPC (scatdepth.v1.DepthService, grpc.health.v1, reflection); 9090: Prometheus /metrics.
EXPOSE 50051 9090
USER 10001:10001
# SIGTERM drains: readiness off, in-flight frames finish within server.drain_grace_seconds.
STOPSIGNAL SIGTERM
# Ready = grpc.health.v1 says SERVING for scatdepth.v1.DepthService (scat-client health exits 0
# only then). Docker honours it; podman keeps it with `--format docker`.
HEALTHCHECK --interval=10s --timeout=5s --start-period=60s --retries=3 \
  CMD /usr/local/bin/scat-client health --server "127.0.0.1:${SCAT_PORT}" || exit 1
ENTRYPOINT ["/bin/sh", "-c", "exec /usr/local/bin/scat-serve --model \"$SCAT_MODEL\" --host 0.0.0.0 --port \"$SCAT_PORT\" --metrics-host 0.0.0.0 --metrics-port \"$SCAT_METRICS_PORT\" ${SCAT_CONFIG:+--config \"$SCAT_CONFIG\"} $SCAT_EXTRA_ARGS \"$@\"", "scat-serve"]

FROM runtime AS train
COPY --from=builder /src/build/bin/scat-train /src/build/bin/scat-eval /src/build/bin/scat-synth /src/build/bin/scat-corrupt \
     /src/build/bin/scat-export /src/build/bin/scat-calibrate /src/build/bin/scat-video-frames /src/build/bin/scat-inspect \
     /usr/local/bin/
USER 10001:10001
WORKDIR /work
ENTRYPOINT ["/usr/local/bin/scat-train"]
CMD ["--help"]
