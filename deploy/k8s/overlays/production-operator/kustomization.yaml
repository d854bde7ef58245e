# production plus a ServiceMonitor, for clusters that run the Prometheus Operator.
#   kubectl apply -k deploy/k8s/overlays/production-operator
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: scatdepth
resources:
  - ../production
components:
  - ../../components/service-monitor
