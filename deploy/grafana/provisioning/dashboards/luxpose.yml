apiVersion: 1
providers:
  - name: luxpose
    folder: luxpose
    type: file
    disableDeletion: true
    options:
      path: /var/lib/grafana/dashboards
