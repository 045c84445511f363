# The service with Docker Compose: `docker compose -f deploy/compose.yaml up`.
services:
  nearimpact:
    build:
      context: ..
    image: nearimpact
    ports:
      - "8080:8080"
    # SIGTERM drains: 5 s of drain delay (NEARIMPACT_DRAIN_DELAY_S), then up to 30 s for the
    # requests in flight (NEARIMPACT_SHUTDOWN_GRACE_S). Compose would kill after 10 s.
    stop_signal: SIGTERM
    stop_grace_period: 40s
    read_only: true
    cap_drop:
      - ALL
    security_opt:
      - no-new-privileges:true
    restart: unless-stopped
