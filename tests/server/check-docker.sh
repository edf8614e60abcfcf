#!/usr/bin/env bash
# Checks docker/Dockerfile against deps/debian-packages.txt by reading it (no Docker engine
# runs here).  The rule (stated in the Dockerfile's header):
#  1. the build stage installs the list through scripts/deps.sh (the script `make deps` runs)
#     and installs no other package;
#  2. every runtime package is a non -dev package of the list or a direct dependency of a -dev
#     package of the list (read with dpkg-query: the dev packages are installed here);
#  3. every shared library flexascentd and flexascent need belongs to a runtime package or to
#     libc6 (in the base image);
#  4. the container listens on 0.0.0.0:8080, runs as a non-root user, has EXPOSE 8080, a
#     curl HEALTHCHECK and a VOLUME for the data directory; both stages are debian:12-slim.
# Prints "FAIL ..." lines and exits non-zero on any mismatch.
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
df=${DOCKERFILE:-$root/docker/Dockerfile}
list="$root/deps/debian-packages.txt"
BUILD=${BUILD:-build}
bad=0
no() { echo "FAIL docker: $*"; bad=1; }

[ -f "$df" ] || { no "docker/Dockerfile missing"; exit 1; }
# the list, as scripts/deps.sh reads it
mapfile -t pkgs < <(sed -e 's/#.*//' -e 's/[[:space:]]//g' -e '/^$/d' -e 's/?$//' "$list")
[ ${#pkgs[@]} -gt 0 ] || no "empty package list"

# Stages (logical lines: continuation backslashes joined)
joined=$(sed -e ':a' -e '/\\$/N; s/\\\n/ /; ta' "$df" | grep -v '^[[:space:]]*#')
build_stage=$(echo "$joined" | awk '/^FROM /{n++} n==1')
run_stage=$(echo "$joined" | awk '/^FROM /{n++} n==2')
[ "$(echo "$joined" | grep -c '^FROM debian:12-slim')" = 2 ] || no "expected two stages FROM debian:12-slim"

# 1. build stage
echo "$build_stage" | grep -q 'COPY deps/' || no "build stage does not copy deps/"
echo "$build_stage" | grep -Eq 'RUN .*scripts/deps\.sh' || no "build stage does not run scripts/deps.sh"
if echo "$build_stage" | grep -Eq 'apt-get +install|apt +install|dpkg +-i'; then
  no "build stage installs packages outside scripts/deps.sh"
fi
grep -q 'debian-packages.txt' "$root/scripts/deps.sh" || no "scripts/deps.sh does not read deps/debian-packages.txt"

# 2. runtime packages
rt=$(echo "$run_stage" | sed -n 's/^ARG RUNTIME_PACKAGES="\(.*\)"/\1/p')
[ -n "$rt" ] || no "no ARG RUNTIME_PACKAGES in the runtime stage"
echo "$run_stage" | grep -Eq 'apt-get install .*\$RUNTIME_PACKAGES' || no "runtime stage does not install \$RUNTIME_PACKAGES"
n_install=$(echo "$run_stage" | grep -oE 'apt-get install' | wc -l)
[ "$n_install" = 1 ] || no "runtime stage has $n_install apt-get install commands (want 1)"
allowed=()
for p in "${pkgs[@]}"; do
  case $p in
    *-dev)
      deps=$(dpkg-query -W -f='${Depends}' "$p" 2>/dev/null) || { no "$p is not installed here (make deps)"; continue; }
      for d in $(echo "$deps" | tr ',|' '\n\n' | sed -e 's/(.*)//' -e 's/:any//' -e 's/[[:space:]]//g'); do allowed+=("$d"); done ;;
    *) allowed+=("$p") ;;
  esac
done
for p in $rt; do
  printf '%s\n' "${allowed[@]}" | grep -qx "$p" || no "runtime package $p is neither in the list nor a dependency of a -dev package in it"
done

# 3. shared libraries of the binaries
for bin in "$root/$BUILD/flexascentd" "$root/$BUILD/flexascent"; do
  [ -x "$bin" ] || { no "$bin missing (build first)"; continue; }
  for lib in $(readelf -d "$bin" | awk '/NEEDED/{gsub(/[][]/,"",$5); print $5}'); do
    path=$(ldconfig -p | awk -v l="$lib" '$1 == l {print $NF; exit}')
    [ -n "$path" ] || { no "$lib not found"; continue; }
    owner=""
    for cand in "$path" "$(readlink -f "$path")" "${path/#\/usr\/lib/\/lib}" "${path/#\/lib/\/usr\/lib}"; do
      owner=$(dpkg -S "$cand" 2>/dev/null | head -1 | cut -d: -f1) && [ -n "$owner" ] && break
    done
    [ -n "$owner" ] || { no "$lib: owning package unknown"; continue; }
    [ "$owner" = libc6 ] && continue
    case $owner in libasan*|libubsan*|libtsan*) continue ;; esac  # a SANITIZER= build
    echo " $rt " | grep -q " $owner " || no "$(basename "$bin") needs $lib from $owner, not in RUNTIME_PACKAGES"
  done
done

# 4. the container
echo "$run_stage" | grep -Eq '^USER +[a-z]' || no "no non-root USER"
echo "$run_stage" | grep -Eq '^USER +(root|0)( |$)' && no "USER is root"
echo "$run_stage" | grep -Eq '^EXPOSE +8080' || no "no EXPOSE 8080"
echo "$run_stage" | grep -Eq '^HEALTHCHECK .*CMD +curl .*8080/health' || no "no curl HEALTHCHECK on /health"
echo "$run_stage" | grep -Eq '^VOLUME ' || no "no VOLUME"
vol=$(echo "$run_stage" | sed -n 's/^VOLUME \["\(.*\)"\]/\1/p')
echo "$run_stage" | grep -E '^ENTRYPOINT' | grep -q '"0.0.0.0:8080"' || no "ENTRYPOINT does not listen on 0.0.0.0:8080"
echo "$run_stage" | grep -E '^ENTRYPOINT' | grep -q "\"--data\", \"$vol\"" || no "--data is not the VOLUME ($vol)"
[ -f "$root/docker/compose.yaml" ] || no "docker/compose.yaml missing"
grep -q 'dockerfile: docker/Dockerfile' "$root/docker/compose.yaml" || no "compose.yaml does not build docker/Dockerfile"

[ $bad = 0 ] && echo "docker: Dockerfile agrees with deps/debian-packages.txt (${#pkgs[@]} packages; runtime: $rt)"
exit $bad
