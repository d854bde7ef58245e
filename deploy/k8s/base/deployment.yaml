# scat-serve: the gRPC depth server, image target `serve` of deploy/docker/Dockerfile.
# The image's entry point runs
#   scat-serve --model $SCAT_MODEL --host 0.0.0.0 --port $SCAT_PORT --metrics-host 0.0.0.0
#              --metrics-port $SCAT_METRICS_PORT --config $SCAT_CONFIG $SCAT_EXTRA_ARGS <args>
# so the ports below are set once, in env, and repeated as numbers where Kubernetes needs
# them (containerPort, probes, Services); deploy/tests/check_k8s.py checks that they agree.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: scat-serve
  labels:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: serve
spec:
  replicas: 1
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: scatdepth
      app.kubernetes.io/component: serve
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0   # a new pod is ready before an old one drains
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: scatdepth
        app.kubernetes.io/component: serve
    spec:
      # The server needs no Kubernetes API access.
      automountServiceAccountToken: false
      # No <SERVICE>_PORT variables: a Service named "scat" would otherwise set SCAT_PORT.
      enableServiceLinks: false
      # Longer than the preStop sleep (10 s) + server.drain_delay_seconds (0) +
      # server.drain_grace_seconds (30, serve.yaml), so the kubelet's SIGKILL never cuts a
      # drain short.
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001      # the image's user `scat`
        runAsGroup: 10001
        fsGroup: 10001        # mounted Secrets and volumes readable by that group
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: scat-serve
          image: scatdepth-serve:latest
          imagePullPolicy: IfNotPresent
          # Appended to the entry point's flags; overlays append more (TLS, token, watch).
          args: ["--log-level", "info"]
          env:
            - name: SCAT_PORT
              value: "50051"
            - name: SCAT_METRICS_PORT
              value: "9090"
            - name: SCAT_CONFIG
              value: /etc/scatdepth/config/serve.yaml
            # The model in the image layer; components/model-volume mounts a volume instead.
            - name: SCAT_MODEL
              value: /models/default.ckpt
            # LibTorch threads = the CPU limit (serve.yaml: server.torch_threads 0 reads
            # OMP_NUM_THREADS); without it LibTorch would start one thread per node core.
            - name: OMP_NUM_THREADS
              valueFrom:
                resourceFieldRef:
                  containerName: scat-serve
                  resource: limits.cpu
                  divisor: "1"
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics
              containerPort: 9090
              protocol: TCP
          # grpc.health.v1 (server/depth_server.cc): service "" is SERVING while the process
          # serves (liveness); "scatdepth.v1.DepthService" is SERVING only once the model is
          # loaded and warmed up, and NOT_SERVING again while draining (readiness). The
          # kubelet's gRPC probe speaks plaintext only: the TLS overlay replaces these.
          startupProbe:
            grpc:
              port: 50051
              service: scatdepth.v1.DepthService
            periodSeconds: 2
            timeoutSeconds: 2
            failureThreshold: 60      # 2 minutes to load and warm up the model
          readinessProbe:
            grpc:
              port: 50051
              service: scatdepth.v1.DepthService
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
            successThreshold: 1
          livenessProbe:
            grpc:
              port: 50051
              service: ""
            periodSeconds: 10
            timeoutSeconds: 5         # a saturated server still answers, if slowly
            failureThreshold: 3
          lifecycle:
            # Keep serving while the endpoint removal reaches kube-proxy, DNS and clients;
            # SIGTERM (the image's STOPSIGNAL) comes after this, then the server drains.
            preStop:
              exec:
                command: ["/bin/sleep", "10"]
          # Sized from the measured resident size of scat-serve with models/default.ckpt
          # (docs/deploy.md, "Kubernetes"): 310 MiB ready, 534 MiB after 8 concurrent KITTI
          # frames, 977 MiB after 16 concurrent 1920x1080 frames; memory is kept at its peak
          # (the malloc policy of core/util/allocator.cc), so the limit covers the peak.
          resources:
            requests:
              cpu: "2"
              memory: 768Mi
            limits:
              cpu: "2"
              memory: 1536Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            runAsNonRoot: true
            runAsUser: 10001
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: config
              mountPath: /etc/scatdepth/config
              readOnly: true
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: config
          configMap:
            name: scat-serve-config
        - name: tmp
          emptyDir:
            sizeLimit: 64Mi
