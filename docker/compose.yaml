# docker compose -f docker/compose.yaml up --build
# The API is published on the host's loopback only; put a TLS proxy in front for other hosts.
#
# To require a bearer token: keep it OUTSIDE the repository (the build context), in a file the
# container's user (uid 999, gid 999) can read, e.g.
#   sudo install -d -m 0755 /etc/flexascent
#   head -c 32 /dev/urandom | od -An -tx1 | tr -d ' \n' | sudo tee /etc/flexascent/token >/dev/null
#   sudo chown 999:999 /etc/flexascent/token && sudo chmod 0400 /etc/flexascent/token
# then uncomment the `command`, `secrets` (service) and `secrets` (top level) lines below.
# Compose mounts the file at /run/secrets/flexascent_token with the host file's owner and
# mode, so the chown above is what lets the daemon read it; an unreadable token file makes
# the daemon exit at start with a message naming the file (see `docker compose logs`).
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
    # command: ["--token-file", "/run/secrets/flexascent_token"]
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
#     file: /etc/flexascent/token
