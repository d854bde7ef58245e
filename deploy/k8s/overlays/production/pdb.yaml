# At most one scat-serve pod down at a time for voluntary disruptions (node drains,
# upgrades); with the HPA's floor of 2 one pod always serves.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: scat-serve
  labels:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: serve
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: scatdepth
      app.kubernetes.io/component: serve
