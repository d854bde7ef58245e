# The server flags for the mounted Secrets, and probes that work over TLS.
#
# The kubelet's native gRPC probe dials plaintext (Kubernetes has no TLS mode for it outside
# an alpha feature gate), so against a TLS server it fails and the pods would never become
# ready. Readiness and startup therefore run `scat-client health` in the container (the
# image ships it), which verifies the server's certificate against ca.crt and exits 0 only
# when grpc.health.v1 says SERVING for scatdepth.v1.DepthService; liveness is a TCP connect
# to the gRPC port. The certificate must name `scat-serve-grpc` (the --tls-server-name
# below) besides the names clients use (docs/deploy.md).
- op: add
  path: /spec/template/spec/containers/0/args/-
  value: --tls-cert
- op: add
  path: /spec/template/spec/containers/0/args/-
  value: /etc/scatdepth/tls/tls.crt
- op: add
  path: /spec/template/spec/containers/0/args/-
  value: --tls-key
- op: add
  path: /spec/template/spec/containers/0/args/-
  value: /etc/scatdepth/tls/tls.key
- op: add
  path: /spec/template/spec/containers/0/args/-
  value: --auth-token-file
- op: add
  path: /spec/template/spec/containers/0/args/-
  value: /etc/scatdepth/auth/token
- op: replace
  path: /spec/template/spec/containers/0/startupProbe
  value:
    exec:
      command: ["/usr/local/bin/scat-client", "--server", "127.0.0.1:50051", "--timeout", "2",
                "--tls-ca", "/etc/scatdepth/tls/ca.crt", "--tls-server-name", "scat-serve-grpc", "health"]
    periodSeconds: 2
    timeoutSeconds: 3
    failureThreshold: 60
- op: replace
  path: /spec/template/spec/containers/0/readinessProbe
  value:
    exec:
      command: ["/usr/local/bin/scat-client", "--server", "127.0.0.1:50051", "--timeout", "2",
                "--tls-ca", "/etc/scatdepth/tls/ca.crt", "--tls-server-name", "scat-serve-grpc", "health"]
    periodSeconds: 5
    timeoutSeconds: 3
    failureThreshold: 2
    successThreshold: 1
- op: replace
  path: /spec/template/spec/containers/0/livenessProbe
  value:
    tcpSocket:
      port: 50051
    periodSeconds: 10
    timeoutSeconds: 5
    failureThreshold: 3
