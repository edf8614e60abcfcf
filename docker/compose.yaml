# docker compose -f docker/compose.yaml up --build
# The API is published on the host's loopback only; put a TLS proxy in front for other hosts.
# To require a token: create ./token (one line), uncomment the secret lines below.
services:
  flexascentd:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: flexascent:latest
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - flexascent-data:/var/lib/flexascent
    # command: ["--workers", "2", "--queue-max", "1000", "--token-file", "/run/secrets/flexascent_token"]
    # secrets:
    #   - flexascent_token
    restart: unless-stopped
    stop_signal: SIGTERM
    stop_grace_period: 10s
    read_only: true
    tmpfs:
      - /tmp
    security_opt:
      - no-new-privileges:true
volumes:
  flexascent-data:
# secrets:
#   flexascent_token:
#     file: ./token
