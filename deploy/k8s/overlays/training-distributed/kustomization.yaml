# Distributed training as an Indexed Job with a headless Service for the rendezvous, in the
# environment torchrun gives each process (RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT).
#
# NOT WORKING YET: scat-train has no distributed (c10d) mode; it ignores these variables, so
# today each index trains on its own, into its own run folder (runs/dist/rank-N). This is the
# manifest for when the c10d mode lands (docs/deploy.md, "Kubernetes").
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: scatdepth-train
resources:
  - pvc.yaml
  - service.yaml
  - job.yaml
