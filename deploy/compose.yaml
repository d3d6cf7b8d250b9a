# Plaintext:        docker compose -f deploy/compose.yaml up --build
# Mutual TLS:       deploy/make_certs.sh deploy/tls localhost && chown -R 10001:10001 deploy/tls
#                   docker compose -f deploy/compose.yaml --profile tls up --build planner-tls
# (deploy/README.md). Both have a plaintext grpc.health.v1-only port for the health check, so it
# works whether the service port requires TLS or not.
name: mspddp-planner

x-planner: &planner
  build:
    context: ..
    dockerfile: deploy/Dockerfile
  image: mspddp-planner:latest
  # Longer than the server's drain (MSPDDP_GRACE_S) so in-flight solves finish before SIGKILL.
  stop_grace_period: 45s
  healthcheck:
    test: ["CMD", "mspddp-client", "health", "--server", "127.0.0.1:8081"]
    interval: 10s
    timeout: 3s
    start_period: 5s
    retries: 3
  restart: unless-stopped
  read_only: true
  security_opt:
    - no-new-privileges:true
  cap_drop:
    - ALL

x-environment: &environment
  MSPDDP_LISTEN: "0.0.0.0:50051"
  MSPDDP_HEALTH_LISTEN: "127.0.0.1:8081"
  MSPDDP_METRICS_LISTEN: "0.0.0.0:9090"
  MSPDDP_WORKERS: "2"
  MSPDDP_MAX_QUEUE: "64"
  MSPDDP_GRACE_S: "30"
  MSPDDP_MAX_CONNECTION_AGE_S: "300"

services:
  planner:
    <<: *planner
    ports:
      - "50051:50051"
      - "9090:9090"
    environment:
      <<: *environment

  # Mutual TLS with the files of deploy/make_certs.sh in deploy/tls (readable by uid 10001).
  planner-tls:
    <<: *planner
    profiles: ["tls"]
    ports:
      - "50052:50051"
      - "9091:9090"
    volumes:
      - ./tls:/etc/mspddp/tls:ro
    environment:
      <<: *environment
      MSPDDP_TLS_CERT: /etc/mspddp/tls/server.pem
      MSPDDP_TLS_KEY: /etc/mspddp/tls/server.key
      MSPDDP_TLS_CLIENT_CA: /etc/mspddp/tls/ca.pem
