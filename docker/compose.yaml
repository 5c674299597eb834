# ikd replicas, Prometheus scraping every one of them, and Grafana with the
# ikd dashboard. From the repository root:
#   docker compose -f docker/compose.yaml up --build --scale ikd=3
#   (or docker-compose -f docker/compose.yaml up --build --scale ikd=3)
# Then Grafana at http://127.0.0.1:3000 (dashboard "ikd"), Prometheus at
# http://127.0.0.1:9090, and load spread over every replica with
#   docker compose -f docker/compose.yaml run --rm load
# The playground and HTTP/JSON gateway at http://127.0.0.1:8080 (with more
# replicas each takes the next free port of 8080-8089, loopback only).
# ikd publishes no fixed host port, so any number of replicas can run; inside
# the compose network the name `ikd` resolves to every replica (Docker's DNS),
# which is what Prometheus' dns_sd_configs and `ik --lb round_robin` use.
services:
  ikd:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: ikd:latest
    # gRPC and metrics inside the network only (see Dockerfile ENTRYPOINT).
    expose:
      - "50051"
      - "9464"
      - "8080"
    # The HTTP gateway on the host's loopback only; a range, so that
    # --scale ikd=N (N <= 10) still starts.
    ports:
      - "127.0.0.1:8080-8089:8080"
    # Shadow-verify 1% of answers (ik_verifications_total on the dashboard).
    command: ["--verify-sample", "0.01"]
    # Descriptors: a container gets the engine's limits (dockerd's own hard
    # limit, commonly 1048576); ikd raises its soft limit to the hard one at
    # start and caps gRPC connections below it (--max-connections, at most
    # 4096). A `ulimits: nofile:` here must not exceed what the engine may
    # grant, or the containers do not start.
    # Also a restart when ikd exits 1 because gRPC's own (TLS) listener
    # stopped accepting.
    restart: unless-stopped
    # docker stop sends SIGTERM; ikd drains within its --grace-period (5 s).
    stop_grace_period: 10s
    read_only: true
    healthcheck:
      test: ["CMD", "ik", "health", "--server", "127.0.0.1:50051", "--timeout", "2"]
      interval: 10s
      timeout: 3s
      retries: 3
      start_period: 5s

  prometheus:
    image: prom/prometheus:v2.42.0
    command:
      - --config.file=/etc/prometheus/prometheus.yml
      - --storage.tsdb.path=/prometheus
      - --storage.tsdb.retention.time=2d
    volumes:
      - ./prometheus.yml:/etc/prometheus/prometheus.yml:ro
    ports:
      - "127.0.0.1:9090:9090"
    depends_on:
      - ikd
    restart: unless-stopped

  grafana:
    image: grafana/grafana:10.4.2
    environment:
      GF_AUTH_ANONYMOUS_ENABLED: "true"
      GF_AUTH_ANONYMOUS_ORG_ROLE: Viewer
      GF_DASHBOARDS_DEFAULT_HOME_DASHBOARD_PATH: /var/lib/grafana/dashboards/ikd.json
    volumes:
      - ./grafana/provisioning:/etc/grafana/provisioning:ro
      - ./grafana/dashboards:/var/lib/grafana/dashboards:ro
    ports:
      - "127.0.0.1:3000:3000"
    depends_on:
      - prometheus
    restart: unless-stopped

  # Bounded load over every replica: `docker compose ... run --rm load`.
  load:
    image: ikd:latest
    profiles: ["load"]
    entrypoint: ["ik"]
    command: ["load", "--server", "dns:///ikd:50051", "--lb", "round_robin",
              "--rpc", "batch", "--batch-size", "1000", "--concurrency", "4",
              "--duration", "60s"]
    depends_on:
      - ikd
