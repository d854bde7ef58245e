# TLS certificate, key and CA from the Secret scat-serve-tls (type kubernetes.io/tls, with
# ca.crt: the CA the readiness check verifies the server against), and the bearer token from
# the Secret scat-serve-token (key `token`), mounted read-only. Pods spread over nodes.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: scat-serve
spec:
  template:
    spec:
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: scatdepth
              app.kubernetes.io/component: serve
      containers:
        - name: scat-serve
          volumeMounts:
            - name: tls
              mountPath: /etc/scatdepth/tls
              readOnly: true
            - name: auth
              mountPath: /etc/scatdepth/auth
              readOnly: true
      volumes:
        - name: tls
          secret:
            secretName: scat-serve-tls
            defaultMode: 0440
        - name: auth
          secret:
            secretName: scat-serve-token
            defaultMode: 0440
            items:
              - key: token
                path: token
