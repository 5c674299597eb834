# ikd container image: build stage with Debian's -dev packages, slim runtime
# stage with only the shared libraries. Build from the repository root:
#   docker build -f docker/Dockerfile -t ikd .
FROM debian:bookworm AS build
COPY scripts/setup.sh /src/scripts/setup.sh
RUN /src/scripts/setup.sh
COPY . /src
RUN cmake -S /src -B /build -DCMAKE_BUILD_TYPE=Release -DIK_BUILD_TESTS=OFF \
 && cmake --build /build --parallel "$(nproc)" --target ikd ik

FROM debian:bookworm-slim AS runtime
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libgrpc++1.51 libprotobuf32 libprometheus-cpp-pull1.0 \
      libprometheus-cpp-core1.0 \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /build/server/ikd /build/client/ik /usr/local/bin/
RUN useradd --system --uid 10001 ikd
USER ikd
# Inside a container ikd must listen on all interfaces to be reachable.
EXPOSE 50051 9464
HEALTHCHECK --interval=10s --timeout=3s \
  CMD ["ik", "health", "--server", "127.0.0.1:50051", "--timeout", "2"]
ENTRYPOINT ["ikd", "--listen", "0.0.0.0:50051", "--metrics-listen", "0.0.0.0:9464"]
