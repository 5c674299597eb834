# ikd's edge proxy image: Debian's HAProxy with docker/edge/haproxy.cfg, in
# front of ikd's gRPC port (docs/operations.md, "Edge proxy"). Its own image
# beside ikd's (docker/Dockerfile stays ikd alone); the build context is this
# folder:
#   docker build --network host -t ikd-edge docker/edge
#   docker run --rm -p 127.0.0.1:50051:50051 -e EDGE_IKD_ADDRESS=HOST:50051 ikd-edge
# docker/compose.yaml runs it as the `edge` service, docker/k8s/ikd.yaml as a
# sidecar in every ikd pod.
FROM debian:bookworm-slim
LABEL org.opencontainers.image.title="ikd-edge" \
      org.opencontainers.image.description="HAProxy in front of ikd's gRPC port (HTTP/2 rapid reset and connection limits)"
# bookworm's haproxy 2.6 with its security updates; nothing else.
RUN apt-get update \
 && apt-get install -y --no-install-recommends haproxy \
 && rm -rf /var/lib/apt/lists/*
# A fixed non-root UID (ikd's image uses 10001); both ports are above 1024.
RUN useradd --system --uid 10002 --no-create-home --shell /usr/sbin/nologin ikd-edge
# The configuration's addresses (see the top of haproxy.cfg): clients on
# 50051, /healthz and /metrics on 8404, ikd by its compose service name.
ENV EDGE_GRPC_LISTEN=:50051 \
    EDGE_HEALTH_LISTEN=:8404 \
    EDGE_IKD_ADDRESS=ikd:50051 \
    EDGE_IKD_SERVERS=10
USER 10002:10002
EXPOSE 50051 8404
# Healthy while HAProxy answers and sees at least one ikd up (monitor-uri in
# haproxy.cfg); bash's /dev/tcp, as the image has no HTTP client.
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8404 && printf 'GET /healthz HTTP/1.0\\r\\n\\r\\n' >&3 && head -n 1 <&3 | grep -q ' 200 '"]
# SIGUSR1: HAProxy stops accepting and lets open calls finish, at most
# hard-stop-after (haproxy.cfg) before it exits.
STOPSIGNAL SIGUSR1
# -db: foreground, logs to stderr (docker logs).
ENTRYPOINT ["haproxy", "-db", "-f", "/etc/haproxy/edge.cfg"]
# Last, so that an edit to it rebuilds this one layer only (on the vfs
# storage driver every later step would copy the whole image again). The
# host test (tests/attack/edge_proxy_test.py) runs this file with the same
# HAProxy.
COPY haproxy.cfg /etc/haproxy/edge.cfg
