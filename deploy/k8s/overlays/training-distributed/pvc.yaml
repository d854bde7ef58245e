# Shared by every rank, on any node: needs a storage class with ReadWriteMany.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: scat-train-dist-work
  labels:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: train-distributed
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 20Gi
