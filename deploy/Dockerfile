# uavcr-server image. Build from the repository root:
#   docker build -f deploy/Dockerfile -t uavcr-server .
# Run (the default model is baked into /models; mount a model root over it for more):
#   docker run --rm -p 127.0.0.1:50051:50051 -p 127.0.0.1:9464:9464 uavcr-server
#
# Two stages: the build stage installs deploy/packages.txt (the list deploy/setup.sh
# installs, so image and developer builds cannot drift) but for libtorch-dev, and builds only
# the server and the simulated-traffic client, in Release, without tests and with
# UAVCR_WITH_TORCH=OFF. Neither binary links LibTorch (the server reads models through the
# torch-free model store and serves them with the Eigen DGN), so the runtime stage carries
# only the gRPC, protobuf and prometheus-cpp libraries.

ARG DEBIAN_TAG=12

FROM debian:${DEBIAN_TAG} AS build
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ENV DEBIAN_FRONTEND=noninteractive
COPY deploy/packages.txt /tmp/packages.txt
# Package versions are those of the Debian 12 release (frozen but for security updates), the
# same ones deploy/setup.sh installs on a developer machine; packages.txt is the one list.
# libtorch-dev (about 1 GB with its dependencies) and libgloo-dev (its c10d headers) are only
# for the trainer.
# hadolint ignore=DL3008
RUN apt-get update \
 && grep -v -e '^\s*#' -e '^libtorch-dev$' -e '^libgloo-dev$' /tmp/packages.txt | sed '/^\s*$/d' \
    | xargs apt-get install -y --no-install-recommends \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /src
COPY . .
ARG UAVCR_JOBS=2
# Extra configure options (appended, so they override the defaults here; not
# UAVCR_WITH_TORCH=ON, since libtorch-dev is not installed).
ARG UAVCR_CMAKE_ARGS=""
# UAVCR_CMAKE_ARGS is split into words on purpose (several -D options).
# hadolint ignore=SC2086
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF \
      -DUAVCR_WITH_TORCH=OFF ${UAVCR_CMAKE_ARGS} \
 && cmake --build /build --parallel "${UAVCR_JOBS}" --target uavcr-server uavcr-sim \
 && strip /build/bin/uavcr-server /build/bin/uavcr-sim \
 && /build/bin/uavcr-server --help >/dev/null

FROM debian:${DEBIAN_TAG}-slim AS runtime
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ENV DEBIAN_FRONTEND=noninteractive
# Runtime libraries of uavcr-server and uavcr-sim: the packages owning what `ldd` lists for
# both binaries (libcrypto of libssl3 checks model weights' SHA-256; c-ares, re2, civetweb
# and zlib come in as dependencies).
# hadolint ignore=DL3008
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libabsl20220623 \
      libgrpc++1.51 \
      libgrpc29 \
      libprotobuf32 \
      libprometheus-cpp-core1.0 \
      libprometheus-cpp-pull1.0 \
      libssl3 \
 && rm -rf /var/lib/apt/lists/* \
 && groupadd --system --gid 10001 uavcr \
 && useradd --system --uid 10001 --gid uavcr --no-create-home \
      --home-dir /nonexistent --shell /usr/sbin/nologin uavcr

COPY --from=build /build/bin/uavcr-server /build/bin/uavcr-sim /usr/local/bin/
# The bundled default model, owned by root and read-only to the server: the service only
# reads its model root, so a compromised process cannot rewrite the models it serves.
COPY deploy/models/ /models/
RUN chmod -R u=rwX,go=rX /models \
 && /usr/local/bin/uavcr-server --help >/dev/null \
 && /usr/local/bin/uavcr-sim --help >/dev/null

# Every flag of `uavcr-server --help` has an environment variable (flags win over them);
# `docker run -e UAVCR_FALLBACK_POLICY=unavailable ...` or extra arguments after the image
# name change the rest. The admin service stays on loopback: reach it with `docker exec`
# (or kubectl port-forward), never through a published port without TLS and
# --admin-token-file.
ENV UAVCR_MODEL_DIR=/models \
    UAVCR_LISTEN=0.0.0.0:50051 \
    UAVCR_ADMIN_LISTEN=127.0.0.1:50052 \
    UAVCR_METRICS_LISTEN=0.0.0.0:9464

# More versions (or other models) arrive here; a complete version directory renamed into
# place is picked up by the poller and hot-swapped. A named volume starts as a copy of the
# bundled model; a bind mount replaces it.
VOLUME ["/models"]
# gRPC (ResolutionAdvisory, grpc.health.v1.Health, reflection) and Prometheus /metrics.
EXPOSE 50051 9464

USER 10001:10001
STOPSIGNAL SIGTERM
# SERVING only once a model (or the configured fallback) is ready. Plaintext: with --tls-cert
# the check needs the client's TLS options as well.
HEALTHCHECK --interval=10s --timeout=3s --start-period=30s --retries=3 \
  CMD ["/usr/local/bin/uavcr-sim", "health", "--target", "127.0.0.1:50051"]

ENTRYPOINT ["/usr/local/bin/uavcr-server"]
CMD []

LABEL org.opencontainers.image.title="uavcr-server" \
      org.opencontainers.image.description="Multi-UAV conflict resolution advisories over gRPC (DGN graph RL policy)"
