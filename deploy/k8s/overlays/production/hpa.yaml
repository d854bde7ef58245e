# Scale scat-serve on CPU and on the live queue depth per pod. The Pods metric
# scat_queue_depth_live is scat_queue_depth{priority="live"} (frames waiting for a forward
# pass) served to the HPA by prometheus-adapter with the rule in deploy/k8s/prometheus-adapter.
# Target 8 = one full batch (batching.max_batch_size) waiting per pod: beyond it a frame
# waits more than one forward pass; the alert ScatDepthQueueSaturated fires at 48.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: scat-serve
  labels:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: serve
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: scat-serve
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
    - type: Pods
      pods:
        metric:
          name: scat_queue_depth_live
        target:
          type: AverageValue
          averageValue: "8"
  behavior:
    scaleUp:
      stabilizationWindowSeconds: 0
      policies:
        - type: Pods
          value: 2
          periodSeconds: 60
    scaleDown:
      # A pod's memory stays at its peak and its drain takes up to 40 s: scale down slowly.
      stabilizationWindowSeconds: 300
      policies:
        - type: Pods
          value: 1
          periodSeconds: 120
