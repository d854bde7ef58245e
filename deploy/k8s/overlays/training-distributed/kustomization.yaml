# Distributed training as an Indexed Job with a headless Service for the rendezvous, in the
# environment torchrun gives each process (RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT).
# scat-train reads them and trains data-parallel on c10d/Gloo (docs/training.md,
# "Data-parallel training"); tested with local ranks on loopback, not on a cluster.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: scatdepth-train
resources:
  - pvc.yaml
  - service.yaml
  - job.yaml
