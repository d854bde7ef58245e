# Two Services over the scat-serve pods.
#
# scat-serve-grpc is headless (no cluster IP): its DNS name returns one A record per ready
# pod, so a gRPC client with the round_robin policy and the dns:/// resolver
# (dns:///scat-serve-grpc.<namespace>.svc.cluster.local:50051) spreads its calls over
# every pod. A ClusterIP Service would pin each HTTP/2 connection, and so every call of a
# client, to one pod.
apiVersion: v1
kind: Service
metadata:
  name: scat-serve-grpc
  labels:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: serve
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: serve
  ports:
    - name: grpc
      port: 50051
      targetPort: 50051
      protocol: TCP
---
# Prometheus /metrics of every pod. The prometheus.io annotations are read by the usual
# `kubernetes-service-endpoints` scrape job (it scrapes each endpoint, i.e. each pod);
# clusters with the Prometheus Operator use components/service-monitor instead.
apiVersion: v1
kind: Service
metadata:
  name: scat-serve-metrics
  labels:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: serve-metrics
  annotations:
    prometheus.io/scrape: "true"
    prometheus.io/port: "9090"
    prometheus.io/path: /metrics
    prometheus.io/scheme: http
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: scatdepth
    app.kubernetes.io/component: serve
  ports:
    - name: metrics
      port: 9090
      targetPort: 9090
      protocol: TCP
