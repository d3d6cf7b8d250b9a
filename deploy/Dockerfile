# syntax=docker/dockerfile:1
# Build from the repository root:  docker build -f deploy/Dockerfile -t mspddp-planner .

# ---- build stage: full toolchain and -dev packages, Debian 12 only ----
FROM debian:bookworm AS build
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      build-essential cmake ninja-build pkg-config \
      libeigen3-dev libabsl-dev libspdlog-dev libfmt-dev \
      libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler \
      prometheus-cpp-dev nlohmann-json3-dev \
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
      libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 \
 && rm -rf /var/lib/apt/lists/* \
 && groupadd --system --gid 10001 planner \
 && useradd --system --uid 10001 --gid planner --no-create-home --shell /usr/sbin/nologin planner
COPY --from=build /build/bin/mspddp-server /build/bin/mspddp-client /usr/local/bin/
COPY deploy/entrypoint.sh /usr/local/bin/mspddp-entrypoint
RUN chmod 0755 /usr/local/bin/mspddp-entrypoint

# Server flags come from the environment (see entrypoint.sh); these are the defaults.
ENV MSPDDP_LISTEN=0.0.0.0:50051 \
    MSPDDP_WORKERS=0 \
    MSPDDP_MAX_QUEUE=64 \
    MSPDDP_MAX_WAYPOINTS=1000 \
    MSPDDP_MAX_STEPS=100000 \
    MSPDDP_GRACE_S=30 \
    MSPDDP_MAX_CONNECTION_AGE_S=300

USER 10001:10001
EXPOSE 50051
# The client ships in the image so the health check needs no extra tool (grpc_health_probe is not in Debian).
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["mspddp-client", "health", "--server", "127.0.0.1:50051"]
ENTRYPOINT ["/usr/local/bin/mspddp-entrypoint"]
