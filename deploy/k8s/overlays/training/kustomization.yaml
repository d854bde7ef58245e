# One scat-train process as a Job (image target `train`), on the claim scat-train-work:
# the dataset under /work/data, the run folder under /work/runs.
#   kubectl create namespace scatdepth-train
#   kubectl apply -k deploy/k8s/overlays/training
#   kubectl -n scatdepth-train logs -f job/scat-train
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: scatdepth-train
resources:
  - pvc.yaml
  - job.yaml
