# scat-train, stage 1 of scripts/train-default.sh (supervised on a TinyCity set at 320x96,
# batch 4, 95 minutes; docs/training.md). A retried pod resumes: when the run folder already
# holds last.ckpt (scat-train saves it on SIGTERM and every 200 steps) the command is
# `scat-train --resume`, since a fresh run refuses a folder with a last.ckpt.
apiVersion: batch/v1
kind: Job
metadata:
  name: scat-train
  labels:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: train
spec:
  backoffLimit: 3
  podFailurePolicy:
    rules:
      # Exit 2: bad arguments or data; a retry would fail the same way.
      - action: FailJob
        onExitCodes:
          containerName: scat-train
          operator: In
          values: [2]
      # Evicted or preempted: retry (and resume) without counting against backoffLimit.
      - action: Ignore
        onPodConditions:
          - type: DisruptionTarget
  template:
    metadata:
      labels:
        app.kubernetes.io/name: scatdepth
        app.kubernetes.io/component: train
    spec:
      restartPolicy: Never
      automountServiceAccountToken: false
      enableServiceLinks: false
      # SIGTERM: scat-train saves last.ckpt (a training state is ~200 MB) and exits 130.
      terminationGracePeriodSeconds: 120
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: scat-train
          image: scatdepth-train:latest
          imagePullPolicy: IfNotPresent
          command: ["/bin/sh", "-c"]
          args:
            - |
              RUN=/work/runs/tinycity-supervised
              if [ -f "$RUN/last.ckpt" ]; then exec scat-train --resume --output "$RUN"; fi
              exec scat-train --data /work/data/tinycity --output "$RUN" \
                --set train.mode=supervised --set model.width=320 --set model.height=96 \
                --set train.batch_size=4 --set train.epochs=1000 --set train.time_limit_minutes=95 \
                --set data.val_max_images=80 --set output.checkpoint_every_steps=200 \
                --set train.scheduler_step_epochs=8 --set output.log_every_steps=20
          env:
            # train.threads 0 = OMP_NUM_THREADS: the CPU limit.
            - name: OMP_NUM_THREADS
              valueFrom:
                resourceFieldRef:
                  containerName: scat-train
                  resource: limits.cpu
                  divisor: "1"
          # Not measured: the frame cache (data.frame_cache_mb, 1024 MiB by default), two
          # ResNet-18 networks with their Adam state and the activations of a 4 x 320x96 batch.
          resources:
            requests:
              cpu: "4"
              memory: 6Gi
            limits:
              cpu: "4"
              memory: 8Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            runAsNonRoot: true
            runAsUser: 10001
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: work
              mountPath: /work
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: scat-train-work
        - name: tmp
          emptyDir:
            sizeLimit: 1Gi
