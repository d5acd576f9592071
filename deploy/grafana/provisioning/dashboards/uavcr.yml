# Loads every dashboard JSON from the folder compose.yaml mounts at /etc/grafana/dashboards.
apiVersion: 1

providers:
  - name: uavcr
    orgId: 1
    folder: uavcr
    type: file
    disableDeletion: true
    allowUiUpdates: false
    updateIntervalSeconds: 60
    options:
      path: /etc/grafana/dashboards
      foldersFromFilesStructure: false
