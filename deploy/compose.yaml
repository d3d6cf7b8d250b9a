# docker compose -f deploy/compose.yaml up --build
name: mspddp-planner
services:
  planner:
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    image: mspddp-planner:latest
    ports:
      - "50051:50051"
    environment:
      MSPDDP_LISTEN: "0.0.0.0:50051"
      MSPDDP_WORKERS: "2"
      MSPDDP_MAX_QUEUE: "64"
      MSPDDP_GRACE_S: "30"
      MSPDDP_MAX_CONNECTION_AGE_S: "300"
    # Longer than the server's drain (MSPDDP_GRACE_S) so in-flight solves finish before SIGKILL.
    stop_grace_period: 45s
    healthcheck:
      test: ["CMD", "mspddp-client", "health", "--server", "127.0.0.1:50051"]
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
