# Prometheus scrape config for luxpose-server's /metrics.
global:
  scrape_interval: 5s
  evaluation_interval: 15s

scrape_configs:
  - job_name: luxpose
    metrics_path: /metrics
    static_configs:
      - targets: ["luxpose:9464"]

rule_files:
  - alerts.yml
