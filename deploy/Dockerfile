# syntax=docker/dockerfile:1
# Build from the repository root:  docker build -f deploy/Dockerfile -t mspddp-planner .

# ---- build stage: full toolchain and -dev packages, Debian 12 only ----
FROM debian:bookworm AS build
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      build-essential cmake ninja-build pkg-config \
      libeigen3-dev libabsl-dev libspdlog-dev libfmt-dev prometheus-cpp-dev nlohmann-json3-dev libgeographiclib-dev \
      libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
# Tests and benchmarks stay out of the image; the service and client are all it needs.
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DMSPDDP_BUILD_TESTS=OFF -DMSPDDP_BUILD_BENCH=OFF \
 && cmake --build /build -j"$(nproc)" --target mspddp-server mspddp-client \
 && strip /build/bin/mspddp-server /build/bin/mspddp-client

# ---- runtime stage: only the shared libraries the two programs load ----
FROM debian:bookworm-slim AS runtime
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libabsl20220623 libspdlog1.10 libfmt9 \
      libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 libgeographiclib23 \
 && rm -rf /var/lib/apt/lists/* \
 && groupadd --system --gid 10001 planner \
 && useradd --system --uid 10001 --gid planner --no-create-home --shell /usr/sbin/nologin planner
COPY --from=build /build/bin/mspddp-server /build/bin/mspddp-client /usr/local/bin/
COPY deploy/entrypoint.sh /usr/local/bin/mspddp-entrypoint
RUN chmod 0755 /usr/local/bin/mspddp-entrypoint

# Server flags come from the environment (see entrypoint.sh: every flag has a variable; unset or
# empty = the server's default). These are the container's defaults where they differ: bind every
# interface, a plaintext grpc.health.v1-only port for health checks (they work with TLS on), a
# 30 s drain, connections closed after 300 s so that clients re-resolve.
ENV MSPDDP_LISTEN=0.0.0.0:50051 \
    MSPDDP_HEALTH_LISTEN=0.0.0.0:8081 \
    MSPDDP_GRACE_S=30 \
    MSPDDP_MAX_CONNECTION_AGE_S=300

USER 10001:10001
# 50051 the service (TLS when MSPDDP_TLS_CERT/KEY are set), 8081 health (plaintext), 9090 metrics
# (when MSPDDP_METRICS_LISTEN is set).
EXPOSE 50051 8081 9090
# The client ships in the image so the health check needs no extra tool (grpc_health_probe is not in Debian).
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["mspddp-client", "health", "--server", "127.0.0.1:8081"]
ENTRYPOINT ["/usr/local/bin/mspddp-entrypoint"]
