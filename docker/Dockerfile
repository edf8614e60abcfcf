# flexascentd in a container.  Build from the repository root (the build context; its
# .dockerignore keeps .git, build/ and var/ out, for BuildKit and the classic builder alike):
#   docker build -f docker/Dockerfile -t flexascent .
#   docker run --rm -p 127.0.0.1:8080:8080 -v flexascent-data:/var/lib/flexascent flexascent
# A host directory as the store instead of the named volume: it must be writable by the
# container's user, uid 999 gid 999 (the daemon says so and exits when it is not):
#   sudo install -d -o 999 -g 999 -m 0700 /srv/flexascent
#   docker run --rm -p 127.0.0.1:8080:8080 -v /srv/flexascent:/var/lib/flexascent flexascent
# --workers defaults to the CPUs the container may use (its cpuset and its --cpus quota).
#
# Package rule (checked by tests/server/check-docker.sh, by reading this file):
#   build stage   installs exactly deps/build.txt, through `sh scripts/deps.sh build`: the
#                 file and the script `make run` uses (never the test packages of
#                 deps/test.txt), and strips the two binaries it builds (install -s);
#   runtime stage installs RUNTIME_PACKAGES below, each of which is a non -dev package of
#                 deps/build.txt (the fonts the figures use), a direct dependency of a -dev
#                 package there (its shared library), or curl for the HEALTHCHECK; every
#                 shared library the binaries need is in one of them or in the base image's
#                 libc6.
# Scripts are run through sh, never by their exec bit (a checkout may have lost it).
# No Docker engine runs in the project's CI: the test checks this file by reading it.

FROM debian:12-slim AS build
WORKDIR /src
COPY deps/ deps/
COPY scripts/ scripts/
RUN sh scripts/deps.sh build && rm -rf /var/lib/apt/lists/*
COPY Makefile ./
COPY engine/ engine/
COPY api/ api/
COPY render/ render/
COPY server/ server/
COPY campaign/ campaign/
COPY cli/ cli/
COPY wind/ wind/
COPY ui/ ui/
RUN make -j"$(nproc)" build/flexascentd build/flexascent build/flexascent-plot \
 && install -d /out \
 && install -s -m 0755 build/flexascentd build/flexascent /out/ \
 && install -s -m 0755 build/flexascent-plot /out/

FROM debian:12-slim AS runtime
ARG RUNTIME_PACKAGES="libmicrohttpd12 libsqlite3-0 libzstd1 libcjson1 liblapacke liblapack3 libblas3 libosmesa6 libpng16-16 libfreetype6 fonts-dejavu-core curl"
# uid and gid 999: fixed (a host directory or a token file can be chown'ed to them) and in
# Debian's system range (SYS_UID_MAX 999), so useradd has nothing to warn about
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $RUNTIME_PACKAGES \
 && rm -rf /var/lib/apt/lists/* \
 && groupadd --system --gid 999 flexascent \
 && useradd --system --uid 999 --gid 999 --no-create-home --home-dir /var/lib/flexascent \
      --shell /usr/sbin/nologin flexascent \
 && install -d -o 999 -g 999 -m 0700 /var/lib/flexascent
COPY --from=build /out/flexascentd /out/flexascent /usr/local/bin/
# the renderer's program: `flexascent plot` runs it (docs/render.md)
COPY --from=build /out/flexascent-plot /usr/local/bin/
USER 999:999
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
