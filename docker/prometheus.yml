# Prometheus for docker/compose.yaml: scrapes every ikd replica. Docker's DNS
# answers the service name `ikd` with one A record per replica, so
# `--scale ikd=N` needs no change here; new replicas appear within
# refresh_interval. Checked by `promtool check config` (tests/ecosystem).
global:
  scrape_interval: 5s
  evaluation_interval: 5s

scrape_configs:
  - job_name: ikd
    metrics_path: /metrics
    dns_sd_configs:
      - names: ["ikd"]
        type: A
        port: 9464
        refresh_interval: 5s

  # The edge proxy's own counters (HAProxy's exporter: haproxy_frontend_*,
  # haproxy_backend_*, haproxy_server_*).
  - job_name: edge
    metrics_path: /metrics
    static_configs:
      - targets: ["edge:8404"]

  - job_name: prometheus
    static_configs:
      - targets: ["localhost:9090"]
