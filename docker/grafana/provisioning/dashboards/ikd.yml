# Loads every dashboard JSON in /var/lib/grafana/dashboards (compose.yaml
# mounts docker/grafana/dashboards there).
apiVersion: 1
providers:
  - name: ikd
    folder: ikd
    type: file
    disableDeletion: true
    allowUiUpdates: false
    updateIntervalSeconds: 30
    options:
      path: /var/lib/grafana/dashboards
      foldersFromFilesStructure: false
