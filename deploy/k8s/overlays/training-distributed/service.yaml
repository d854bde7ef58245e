# Headless Service named like the Job's pod subdomain: pod <job>-<index> gets the DNS name
# <job>-<index>.scat-train-dist, so rank 0 is reachable as scat-train-dist-0.scat-train-dist
# (MASTER_ADDR) before any pod is ready.
apiVersion: v1
kind: Service
metadata:
  name: scat-train-dist
  labels:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: train-distributed
spec:
  clusterIP: None
  publishNotReadyAddresses: true
  selector:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: train-distributed
  ports:
    - name: rendezvous
      port: 29500
      targetPort: 29500
      protocol: TCP
