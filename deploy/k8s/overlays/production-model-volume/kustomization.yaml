# production with the model from the volume scat-serve-models (components/model-volume)
# instead of the image layer.
#   kubectl apply -k deploy/k8s/overlays/production-model-volume
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: scatdepth
resources:
  - ../production
components:
  - ../../components/model-volume
