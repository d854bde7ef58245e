# production: at least 2 scat-serve pods spread over nodes, gRPC over TLS with a bearer token,
# autoscaling on CPU and on the live queue depth, a PodDisruptionBudget.
#
# Before applying, create the namespace and the two Secrets (values are yours; nothing
# secret is committed here), see docs/deploy.md, "Kubernetes":
#   kubectl create namespace scatdepth
#   kubectl -n scatdepth create secret generic scat-serve-tls --type=kubernetes.io/tls \
#     --from-file=tls.crt=server.pem --from-file=tls.key=server.key --from-file=ca.crt=ca.pem
#   kubectl -n scatdepth create secret generic scat-serve-token --from-file=token=token.txt
#   kubectl apply -k deploy/k8s/overlays/production
#
# The HPA owns the replica count, so spec.replicas is removed from the Deployment (else every
# `kubectl apply` would reset it); the HPA's minReplicas (2) is the floor (a first apply starts one
# pod, which the HPA raises to 2 at its next sync). The custom metric
# needs prometheus-adapter with the rule in deploy/k8s/prometheus-adapter.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: scatdepth
resources:
  - ../../base
  - hpa.yaml
  - pdb.yaml
patches:
  - path: tls-auth.yaml
  - path: tls-auth-args-probes.yaml
    target:
      kind: Deployment
      name: scat-serve
  - target:
      kind: Deployment
      name: scat-serve
    patch: |-
      - op: remove
        path: /spec/replicas
# Point the image at your registry, e.g.:
# images:
#   - name: scatdepth-serve
#     newName: registry.example.org/scatdepth/scatdepth-serve
#     newTag: "0.1.0"
