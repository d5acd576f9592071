# Prometheus configuration for deploy/compose.yaml: scrapes uavcr-server's /metrics and
# evaluates the alert rules beside this file. On Kubernetes, scrape the pods instead (their
# prometheus.io/* annotations in deploy/k8s/deployment.yaml, or a PodMonitor) and load the
# same alerts.yml.
# Checked with: promtool check config deploy/prometheus/prometheus.yml
global:
  scrape_interval: 15s
  scrape_timeout: 5s
  evaluation_interval: 15s
  external_labels:
    deployment: uavcr-compose

rule_files:
  - alerts.yml

scrape_configs:
  - job_name: uavcr
    metrics_path: /metrics
    static_configs:
      - targets: ["uavcr-server:9464"]
        labels:
          service: uavcr-server
  - job_name: prometheus
    static_configs:
      - targets: ["localhost:9090"]
