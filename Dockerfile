# The nearimpact HTTP service.
#
#   docker build -t nearimpact .
#   docker run --rm -p 8080:8080 --stop-timeout 40 nearimpact
#
# Inside the container the service listens on 0.0.0.0:8080 (NEARIMPACT_BIND); every option
# of `nearimpact --help` can be appended to `docker run` or set through its environment
# variable.
#
# `docker stop` sends SIGTERM and waits --stop-timeout seconds (10 by default) before it
# kills. The service needs its drain delay (5 s) plus its shutdown grace (30 s) to stop
# without dropping an answer, hence `--stop-timeout 40` (compose: `stop_grace_period: 40s`,
# deploy/compose.yaml; Kubernetes: terminationGracePeriodSeconds, deploy/kubernetes). An
# image cannot set its own stop timeout.
#
# Plain Dockerfile syntax, no BuildKit-only features: it builds the same with BuildKit and
# with the classic builder (DOCKER_BUILDKIT=0), and needs no frontend image from a registry.
# The base images are Docker Hub's; where it cannot be reached, deploy/base-images.sh builds
# local stand-ins from Debian's packages under the same names.

# --- build: a release binary of the server package ---------------------------------------
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked -p nearimpact --bin nearimpact \
    && cp target/release/nearimpact /usr/local/bin/nearimpact

# --- run: a slim image with the binary and an unprivileged user ---------------------------
FROM debian:bookworm-slim
RUN groupadd --system --gid 10001 nearimpact \
    && useradd --system --uid 10001 --gid 10001 --no-create-home --shell /usr/sbin/nologin \
        nearimpact
COPY --from=build /usr/local/bin/nearimpact /usr/local/bin/nearimpact
# Numeric, so that an orchestrator can check that it is not root without reading
# /etc/passwd (Kubernetes' runAsNonRoot).
USER 10001:10001
ENV NEARIMPACT_BIND=0.0.0.0:8080
EXPOSE 8080
# The image has no HTTP client: the binary's own `--healthcheck` asks GET /healthz of the
# server on NEARIMPACT_BIND's port and exits 0 on a 200.
HEALTHCHECK --interval=30s --timeout=5s --start-period=5s --retries=3 \
    CMD ["/usr/local/bin/nearimpact", "--healthcheck"]
# SIGTERM (docker stop) drains, then exits 0; a second one ends the drain delay.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/nearimpact"]
