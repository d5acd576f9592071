# Grafana data source for deploy/compose.yaml. The dashboard refers to it by this uid.
apiVersion: 1

datasources:
  - name: Prometheus
    uid: uavcr-prometheus
    type: prometheus
    access: proxy
    url: http://prometheus:9090
    isDefault: true
    editable: false
    jsonData:
      timeInterval: 15s
      httpMethod: POST
