# Checkpoints for scat-serve (a few tens of MB each: models/default.ckpt is 28 MB). Every
# serving pod mounts it, on any node, so it needs a storage class with ReadWriteMany (NFS,
# CephFS, a cloud file share); the pods mount it read-only, and whoever publishes models
# writes it from another pod (docs/deploy.md).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: scat-serve-models
  labels:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: serve
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
