# dev: one scat-serve pod, plaintext gRPC, no token, native gRPC probes; the model from the
# image. For a local cluster (kind, minikube) after loading the image into it:
#   kubectl create namespace scatdepth-dev
#   kubectl apply -k deploy/k8s/overlays/dev
#   kubectl -n scatdepth-dev port-forward deploy/scat-serve 50051:50051 9090:9090
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: scatdepth-dev
resources:
  - ../../base
patches:
  - target:
      kind: Deployment
      name: scat-serve
    patch: |-
      - op: replace
        path: /spec/replicas
        value: 1
