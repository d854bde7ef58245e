apiVersion: 1
providers:
  - name: scatdepth
    folder: scatdepth
    type: file
    options:
      path: /var/lib/grafana/dashboards
