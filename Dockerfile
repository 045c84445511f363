# syntax=docker/dockerfile:1
#
# The nearimpact HTTP service.
#
#   docker build -t nearimpact .
#   docker run --rm -p 8080:8080 nearimpact
#
# Inside the container the service listens on 0.0.0.0:8080 (NEARIMPACT_BIND); every option
# of `nearimpact --help` can be appended to `docker run` or set through its environment
# variable.

# --- build: a release binary of the server package ---------------------------------------
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
# The caches keep the registry and compiled dependencies between builds; the binary is
# copied out of the cached target directory in the same step.
RUN --mount=type=cache,target=/usr/local/cargo/registry \
    --mount=type=cache,target=/src/target \
    cargo build --release --locked -p nearimpact --bin nearimpact \
    && cp target/release/nearimpact /usr/local/bin/nearimpact

# --- run: a slim image with the binary and an unprivileged user ---------------------------
FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --no-create-home --shell /usr/sbin/nologin nearimpact
COPY --from=build /usr/local/bin/nearimpact /usr/local/bin/nearimpact
USER nearimpact
ENV NEARIMPACT_BIND=0.0.0.0:8080
EXPOSE 8080
# The image has no HTTP client: the binary's own `--healthcheck` asks GET /healthz of the
# server on NEARIMPACT_BIND's port and exits 0 on a 200.
HEALTHCHECK --interval=30s --timeout=5s --start-period=5s --retries=3 \
    CMD ["/usr/local/bin/nearimpact", "--healthcheck"]
# SIGTERM (docker stop) drains the requests in flight and exits 0.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/nearimpact"]
