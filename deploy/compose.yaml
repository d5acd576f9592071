# uavcr on one host: the advisory server, Prometheus scraping it, Grafana with its dashboard.
#   cd deploy && docker compose up -d --build
#   gRPC  127.0.0.1:50051   Prometheus http://127.0.0.1:9090   Grafana http://127.0.0.1:3000
# Models: ./models (deploy/models, holding the bundled default) is the server's model root.
# A version written beside it and renamed into ./models/<name>/<version> is picked up by the
# poller and hot-swapped; see the README (Operations).
name: uavcr

services:
  uavcr-server:
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    image: uavcr-server:latest
    init: true
    restart: unless-stopped
    environment:
      UAVCR_MODEL_DIR: /models
      UAVCR_LISTEN: 0.0.0.0:50051
      UAVCR_ADMIN_LISTEN: 127.0.0.1:50052
      UAVCR_METRICS_LISTEN: 0.0.0.0:9464
      # Every flag of `uavcr-server --help` has a variable like these.
      UAVCR_POLL_INTERVAL: 2s
      UAVCR_FALLBACK_POLICY: mvp
      UAVCR_DRAIN_DEADLINE: 10s
      UAVCR_LOG_LEVEL: info
    ports:
      # Plaintext gRPC: published on loopback only. Add --tls-cert/--tls-key before opening it.
      - "127.0.0.1:50051:50051"
    expose:
      - "9464"
    volumes:
      # Read-only: the server never writes its model root.
      - ./models:/models:ro
    read_only: true
    cap_drop: [ALL]
    security_opt:
      - no-new-privileges:true
    # Longer than --drain-deadline, so in-flight requests finish before the kill.
    stop_grace_period: 20s
    stop_signal: SIGTERM

  prometheus:
    image: prom/prometheus:v2.42.0
    restart: unless-stopped
    command:
      - --config.file=/etc/prometheus/prometheus.yml
      - --storage.tsdb.path=/prometheus
      - --storage.tsdb.retention.time=15d
      - --web.listen-address=0.0.0.0:9090
    ports:
      - "127.0.0.1:9090:9090"
    volumes:
      - ./prometheus/prometheus.yml:/etc/prometheus/prometheus.yml:ro
      - ./prometheus/alerts.yml:/etc/prometheus/alerts.yml:ro
      - prometheus-data:/prometheus
    depends_on:
      # Started, not healthy: metrics matter most when the server is not serving.
      uavcr-server:
        condition: service_started

  grafana:
    image: grafana/grafana-oss:9.5.2
    restart: unless-stopped
    environment:
      GF_SECURITY_ADMIN_PASSWORD: ${GRAFANA_ADMIN_PASSWORD:-admin}
      GF_AUTH_ANONYMOUS_ENABLED: "true"
      GF_AUTH_ANONYMOUS_ORG_ROLE: Viewer
      GF_DASHBOARDS_DEFAULT_HOME_DASHBOARD_PATH: /etc/grafana/dashboards/uavcr.json
      GF_USERS_ALLOW_SIGN_UP: "false"
    ports:
      - "127.0.0.1:3000:3000"
    volumes:
      - ./grafana/provisioning:/etc/grafana/provisioning:ro
      - ./grafana/dashboards:/etc/grafana/dashboards:ro
      - grafana-data:/var/lib/grafana
    depends_on:
      prometheus:
        condition: service_started

volumes:
  prometheus-data:
  grafana-data:
