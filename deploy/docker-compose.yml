# luxpose-server with Prometheus and Grafana: `docker compose -f deploy/docker-compose.yml up`
# from the repository root. Grafana: http://localhost:3000 (admin/admin), dashboard
# "luxpose". Prometheus: http://localhost:9090.
services:
  luxpose:
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    # Open for a local try-out only; in a cell network give --tokens FILE instead.
    command: ["--listen", "0.0.0.0:50051", "--db", "/data/luxpose.db",
              "--metrics-listen", "0.0.0.0:9464", "--insecure"]
    volumes:
      - luxpose-data:/data
    ports:
      - "50051:50051"
      - "9464:9464"
  prometheus:
    image: prom/prometheus:v2.42.0
    volumes:
      - ./prometheus.yml:/etc/prometheus/prometheus.yml:ro
      - ./alerts.yml:/etc/prometheus/alerts.yml:ro
    ports:
      - "9090:9090"
  grafana:
    image: grafana/grafana:9.5.2
    volumes:
      - ./grafana/provisioning:/etc/grafana/provisioning:ro
      - ./grafana/dashboards:/var/lib/grafana/dashboards:ro
    ports:
      - "3000:3000"
volumes:
  luxpose-data:
