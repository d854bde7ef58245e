# Two ranks of scat-train (completions = parallelism = WORLD_SIZE). RANK is the pod's
# completion index; rank 0 hosts the c10d store at MASTER_ADDR:MASTER_PORT. A lost rank
# cannot rejoin a static rendezvous (the others stop with UNAVAILABLE), so the Job does not
# retry pods (backoffLimit 0): rerun it, and every rank resumes from the shared last.ckpt.
apiVersion: batch/v1
kind: Job
metadata:
  name: scat-train-dist
  labels:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: train-distributed
spec:
  completionMode: Indexed
  completions: 2
  parallelism: 2
  backoffLimit: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: scatdepth
        app.kubernetes.io/component: train-distributed
    spec:
      subdomain: scat-train-dist
      restartPolicy: Never
      automountServiceAccountToken: false
      enableServiceLinks: false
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
          # One run folder on the shared volume: rank 0 alone writes it, every rank resumes
          # from its last.ckpt. train.batch_size is the global batch (4 per rank here).
          args:
            - |
              RUN=/work/runs/dist
              if [ -f "$RUN/last.ckpt" ]; then exec scat-train --resume --output "$RUN"; fi
              exec scat-train --data /work/data/tinycity --output "$RUN" \
                --set train.mode=supervised --set model.width=320 --set model.height=96 \
                --set train.batch_size=8 --set train.epochs=1000 --set train.time_limit_minutes=95 \
                --set data.val_max_images=80 --set output.checkpoint_every_steps=200 \
                --set train.scheduler_step_epochs=8 --set output.log_every_steps=20
          env:
            - name: RANK
              valueFrom:
                fieldRef:
                  fieldPath: metadata.annotations['batch.kubernetes.io/job-completion-index']
            - name: WORLD_SIZE
              value: "2"
            - name: LOCAL_RANK
              value: "0"
            - name: LOCAL_WORLD_SIZE
              value: "1"
            - name: MASTER_ADDR
              value: scat-train-dist-0.scat-train-dist
            - name: MASTER_PORT
              value: "29500"
            - name: OMP_NUM_THREADS
              valueFrom:
                resourceFieldRef:
                  containerName: scat-train
                  resource: limits.cpu
                  divisor: "1"
          ports:
            - name: rendezvous
              containerPort: 29500
              protocol: TCP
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
            claimName: scat-train-dist-work
        - name: tmp
          emptyDir:
            sizeLimit: 1Gi
