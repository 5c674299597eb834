# ikd container image: a build stage with Debian's -dev packages (the "build"
# group of scripts/packages.txt, nothing the tests or the browser test need)
# and a slim runtime stage with only the shared libraries the binaries load.
# Build from the repository root (.dockerignore keeps the context small):
#   docker build -f docker/Dockerfile -t ikd .
#   docker run --rm -p 127.0.0.1:50051:50051 -p 127.0.0.1:9464:9464 ikd
# The image holds ikd (the entrypoint), the ik client (used by the
# HEALTHCHECK, and for `docker exec ... ik load`) and the ik-verify runner.
# tests/container/ builds this image, runs it and checks it (label container).

# --- build -------------------------------------------------------------------
FROM debian:bookworm AS build
COPY scripts/setup.sh scripts/packages.txt /src/scripts/
RUN /src/scripts/setup.sh build && rm -rf /var/lib/apt/lists/*
COPY . /src
# No compiler cache here: the classic builder has no cache mounts, and a
# cache inside the layer would only grow it.
RUN cmake -S /src -B /build -DCMAKE_BUILD_TYPE=Release -DIK_BUILD_TESTS=OFF \
      -DIK_BUILD_BENCHMARKS=OFF -DIK_CCACHE=OFF \
 && cmake --build /build --parallel "$(nproc)" --target ikd ik ik-verify \
 && strip /build/server/ikd /build/client/ik /build/verify_suite/ik-verify

# --- runtime -----------------------------------------------------------------
FROM debian:bookworm-slim AS runtime
# The project's version (project() in CMakeLists.txt; a test checks that
# they agree and that `ikd --version` in the image says the same).
ARG IKD_VERSION=0.1.0
LABEL org.opencontainers.image.title="ikd" \
      org.opencontainers.image.description="Analytic two-bone inverse kinematics over gRPC" \
      org.opencontainers.image.version="${IKD_VERSION}"
# Shared libraries only (no -dev packages, no compiler). gRPC pulls in absl,
# c-ares, re2, OpenSSL and zlib. The HTTP server (Boost.Beast) is
# header-only: no library of its own.
# Debian's Ceres CMake package links libceres.a statically into ikd (shadow
# verification) and ik-verify, so libceres3 itself is not needed, but the
# libraries Ceres uses are: glog (with gflags, libunwind), SuiteSparse
# CHOLMOD and CXSparse, and ATLAS (liblapack.so.3, libf77blas.so.3). libc6,
# libstdc++6, libgcc-s1, zlib1g and liblzma5 are in the base image.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libgrpc++1.51 \
      libprotobuf32 \
      libprometheus-cpp-core1.0 \
      libgoogle-glog0v6 \
      libcholmod3 \
      libcxsparse3 \
      libatlas3-base \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /build/server/ikd /build/client/ik /build/verify_suite/ik-verify \
     /usr/local/bin/
# A fixed non-root UID, so orchestrators can check runAsNonRoot.
RUN useradd --system --uid 10001 --no-create-home --shell /usr/sbin/nologin ikd
USER 10001:10001
# gRPC (ik.v1.IkService, grpc.health.v1.Health, reflection), /metrics, and
# the HTTP/JSON gateway with the playground (POST /v1/solve..., GET /healthz).
EXPOSE 50051 9464 8080
# The standard gRPC health service, asked through the ik client: exit 0 only
# when ik.v1.IkService is SERVING (NOT_SERVING while draining on SIGTERM).
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["ik", "health", "--server", "127.0.0.1:50051", "--timeout-seconds", "2"]
# Inside a container ikd must listen on all interfaces to be reachable; the
# host decides what is published (compose.yaml publishes only the HTTP
# gateway, on the host's loopback).
# SIGTERM (docker stop) drains gracefully within --grace-period-seconds.
STOPSIGNAL SIGTERM
ENTRYPOINT ["ikd", "--listen", "0.0.0.0:50051", "--metrics-listen", "0.0.0.0:9464", "--http-listen", "0.0.0.0:8080"]
