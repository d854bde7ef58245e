# The training work folder (mounted on /work, the train image's WORKDIR): data/<dataset> to
# train on, runs/<run> that scat-train writes (last.ckpt ~200 MB, best.ckpt, log.jsonl,
# loss.png). Copy the dataset in before starting the Job (docs/deploy.md).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: scat-train-work
  labels:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: train
spec:
  accessModes: ["ReadWriteOnce"]
  resources:
    requests:
      storage: 20Gi
