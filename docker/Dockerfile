# flexascentd in a container.  Build from the repository root:
#   docker build -f docker/Dockerfile -t flexascent .
#   docker run --rm -p 127.0.0.1:8080:8080 -v flexascent-data:/var/lib/flexascent flexascent
#
# Package rule (checked by tests/server/check-docker.sh):
#   build stage   installs exactly deps/debian-packages.txt, through scripts/deps.sh: the same
#                 file and the same script `make deps` uses (so "npm?" means what it means
#                 there: installed only when the npm command is missing).
#   runtime stage installs RUNTIME_PACKAGES below, each of which is either a non -dev package
#                 named in deps/debian-packages.txt (curl for HEALTHCHECK, the fonts the figures
#                 use) or a direct dependency of a -dev package named there (its shared library);
#                 and every shared library the binaries need is in one of them or in the base
#                 image's libc6.
# No Docker engine runs in the project's CI: the test checks this file by reading it.

FROM debian:12-slim AS build
WORKDIR /src
COPY deps/ deps/
COPY scripts/ scripts/
RUN scripts/deps.sh && rm -rf /var/lib/apt/lists/*
COPY Makefile ./
COPY engine/ engine/
COPY api/ api/
COPY render/ render/
COPY server/ server/
COPY cli/ cli/
COPY ui/ ui/
RUN make -j"$(nproc)" build/flexascentd build/flexascent build/flexascent-plot

FROM debian:12-slim AS runtime
ARG RUNTIME_PACKAGES="libmicrohttpd12 libsqlite3-0 libcjson1 liblapacke liblapack3 libblas3 libosmesa6 libpng16-16 libfreetype6 fonts-dejavu-core curl"
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $RUNTIME_PACKAGES \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /var/lib/flexascent --shell /usr/sbin/nologin flexascent \
 && install -d -o flexascent -g flexascent -m 0700 /var/lib/flexascent
COPY --from=build /src/build/flexascentd /src/build/flexascent /src/build/flexascent-plot /usr/local/bin/
USER flexascent
WORKDIR /var/lib/flexascent
VOLUME ["/var/lib/flexascent"]
EXPOSE 8080
# llvmpipe: one thread per render context (the daemon's workers parallelize); no shader
# cache in the data volume
ENV LP_NUM_THREADS=1 \
    MESA_SHADER_CACHE_DISABLE=true
HEALTHCHECK --interval=30s --timeout=3s --start-period=5s --retries=3 \
  CMD curl -fsS http://127.0.0.1:8080/health || exit 1
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/flexascentd", "--listen", "0.0.0.0:8080", "--data", "/var/lib/flexascent"]
CMD []
