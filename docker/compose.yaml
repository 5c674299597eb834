# ikd replicas behind the edge proxy, Prometheus scraping every one of them,
# and Grafana with the ikd dashboard. From the repository root:
#   docker compose -f docker/compose.yaml up --build --scale ikd=3
#   (or docker-compose -f docker/compose.yaml up --build --scale ikd=3)
# gRPC clients connect to the edge proxy (docker/edge: HAProxy) at
# 127.0.0.1:50051 (IKD_EDGE_PORT overrides the host port), e.g.
#   ik solve --server 127.0.0.1:50051 --upper 104 --lower 185 --target 150,160
# it balances every call over the replicas and stands between clients and
# gRPC 1.51's HTTP/2 stack (rapid reset; docs/operations.md, "Edge proxy").
# ikd's own gRPC port is on the compose network only. Then Grafana at
# http://127.0.0.1:3000 (dashboard "ikd"), Prometheus at
# http://127.0.0.1:9090, and bounded load through the edge with
#   docker compose -f docker/compose.yaml run --rm load
# The playground and HTTP/JSON gateway at http://127.0.0.1:8080 (with more
# replicas each takes the next free port of 8080-8089, loopback only).
# ikd publishes no fixed host port, so any number of replicas can run; inside
# the compose network the name `ikd` resolves to every replica (Docker's DNS),
# which is what Prometheus' dns_sd_configs and the edge's resolver use.
services:
  ikd:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: ikd:latest
    # gRPC and metrics inside the network only (see Dockerfile ENTRYPOINT):
    # gRPC clients outside come in through `edge`.
    expose:
      - "50051"
      - "9464"
      - "8080"
    # The HTTP gateway on the host's loopback only; a range, so that
    # --scale ikd=N (N <= 10) still starts.
    ports:
      - "127.0.0.1:8080-8089:8080"
    # Shadow-verify 1% of answers (ik_verifications_total on the dashboard).
    # No per-client connection cap: gRPC clients come in through the edge,
    # so every connection is from its address, one per client connection;
    # the edge limits each client (docker/edge/haproxy.cfg).
    command: ["--verify-sample", "0.01", "--max-connections-per-client", "0"]
    # Descriptors: a container gets the engine's limits (dockerd's own hard
    # limit, commonly 1048576); ikd raises its soft limit to the hard one at
    # start and caps gRPC connections below it (--max-connections, at most
    # 4096). A `ulimits: nofile:` here must not exceed what the engine may
    # grant, or the containers do not start.
    # Also a restart when ikd exits 1 because gRPC's own (TLS) listener
    # stopped accepting.
    restart: unless-stopped
    # docker stop sends SIGTERM; ikd drains within its --grace-period-seconds (5 s).
    stop_grace_period: 10s
    read_only: true
    healthcheck:
      test: ["CMD", "ik", "health", "--server", "127.0.0.1:50051", "--timeout-seconds", "2"]
      interval: 10s
      timeout: 3s
      retries: 3
      start_period: 5s

  # The edge proxy: the only way in to ikd's gRPC port from the host.
  # HAProxy ends HTTP/2 rapid reset and the per-client connection limits
  # here (docker/edge/haproxy.cfg); it finds the replicas through Docker's
  # DNS (the name `ikd`, re-resolved every few seconds).
  edge:
    build:
      context: edge
    image: ikd-edge:latest
    environment:
      EDGE_IKD_ADDRESS: ikd:50051
    # gRPC on the host's loopback; /healthz and HAProxy's /metrics (8404)
    # inside the network only.
    ports:
      - "127.0.0.1:${IKD_EDGE_PORT:-50051}:50051"
    expose:
      - "8404"
    depends_on:
      - ikd
    restart: unless-stopped
    # docker stop sends SIGUSR1 (the image's STOPSIGNAL): open calls get up
    # to hard-stop-after (8 s) to finish.
    stop_grace_period: 10s
    read_only: true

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

  # Bounded load through the edge, which spreads the calls over every
  # replica: `docker compose ... run --rm load`.
  load:
    image: ikd:latest
    profiles: ["load"]
    entrypoint: ["ik"]
    command: ["load", "--server", "edge:50051",
              "--rpc", "batch", "--batch-size", "1000", "--concurrency", "4",
              "--duration", "60s"]
    depends_on:
      - edge
