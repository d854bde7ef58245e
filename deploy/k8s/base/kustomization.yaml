# scat-serve on Kubernetes: the base every serving overlay builds on (docs/deploy.md,
# "Kubernetes"). It sets no namespace and no replica policy of its own beyond one pod; the
# overlays under ../overlays add those. Render: kubectl kustomize deploy/k8s/overlays/dev
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - deployment.yaml
  - services.yaml
# The scat-serve YAML config; the name gets a content hash, so a changed config rolls the pods.
configMapGenerator:
  - name: scat-serve-config
    files:
      - serve.yaml
    options:
      labels:
        app.kubernetes.io/name: scatdepth
        app.kubernetes.io/component: serve
