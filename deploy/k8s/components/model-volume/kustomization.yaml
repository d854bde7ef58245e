# The served checkpoint from a volume instead of the image layer. Add to any serving overlay:
#   components:
#     - ../../components/model-volume
# (overlays/production-model-volume does, on top of production). The claim scat-serve-models
# is mounted read-only on /models, hiding the image's /models/default.ckpt; the server loads
# /models/model.ckpt and polls it every 30 s: replacing the file (write it beside, then
# rename) hot-reloads it after the same validation as ReloadModel, and a bad file is refused
# while the old model keeps serving (docs/server.md, model.watch_interval_seconds).
apiVersion: kustomize.config.k8s.io/v1alpha1
kind: Component
resources:
  - pvc.yaml
patches:
  - target:
      kind: Deployment
      name: scat-serve
    patch: |-
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: --watch-interval-seconds
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: "30"
  - patch: |-
      apiVersion: apps/v1
      kind: Deployment
      metadata:
        name: scat-serve
      spec:
        template:
          spec:
            containers:
              - name: scat-serve
                env:
                  - name: SCAT_MODEL
                    value: /models/model.ckpt
                volumeMounts:
                  - name: models
                    mountPath: /models
                    readOnly: true
            volumes:
              - name: models
                persistentVolumeClaim:
                  claimName: scat-serve-models
                  readOnly: true
