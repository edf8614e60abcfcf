#!/usr/bin/env bash
# Checks docker/Dockerfile, docker/compose.yaml and .dockerignore against the package lists
# (deps/build.txt, deps/test.txt) by reading them: no Docker engine runs here.  The rules
# (stated in the Dockerfile's header):
#  1. the build stage installs deps/build.txt through `sh scripts/deps.sh build` (the script
#     `make run` runs), no other package, none of deps/test.txt;
#  2. no script is run by its exec bit, in the Dockerfile or in the Makefile it runs;
#  3. the build stage strips the two binaries (install -s) and the runtime stage copies the
#     stripped ones (and `install -s` does strip: tried here on the built binaries);
#  4. every runtime package is a non -dev package of deps/build.txt, a direct dependency of a
#     -dev package there (read with dpkg-query: the dev packages are installed here), or curl
#     for the HEALTHCHECK;
#  5. every shared library flexascentd and flexascent need belongs to a runtime package or to
#     libc6 (in the base image);
#  6. a fixed system uid and gid (groupadd/useradd --system with --gid/--uid inside Debian's
#     system range, so useradd does not warn), USER that uid:gid, the data directory theirs;
#  7. the container listens on 0.0.0.0:8080, has EXPOSE 8080, a curl HEALTHCHECK and a VOLUME
#     for the data directory; both stages are debian:12-slim;
#  8. .dockerignore at the root of the build context (read by every builder) keeps .git,
#     build/ and var/ out and none of what the Dockerfile copies; no per-Dockerfile ignore
#     file that BuildKit would read instead;
#  9. compose builds docker/Dockerfile; its token file lies outside the repository (the build
#     context), is mounted where --token-file reads it, and its set-up chowns it to the uid:gid;
# 10. the bind-mount case, with the built daemon: a data directory the image's uid cannot
#     write makes it exit at once with a message saying what to chown; chowned, it serves,
#     and, held to one CPU (taskset, as a cpuset does), defaults to one worker.
# Prints "FAIL ..." lines and exits non-zero on any mismatch.
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
df=${DOCKERFILE:-$root/docker/Dockerfile}
compose=$root/docker/compose.yaml
BUILD=${BUILD:-build}
bad=0
no() { echo "FAIL docker: $*"; bad=1; }
# ldconfig lives in /sbin, which a user's PATH does not hold
ldconfig=$(command -v ldconfig || echo /sbin/ldconfig)

[ -f "$df" ] || { no "docker/Dockerfile missing"; exit 1; }
# the lists, as scripts/deps.sh reads them
mapfile -t build_pkgs < <(sh "$root/scripts/deps.sh" list build)
mapfile -t test_only < <(sh "$root/scripts/deps.sh" list test | grep -vxF -f <(printf '%s\n' "${build_pkgs[@]}"))
[ ${#build_pkgs[@]} -gt 0 ] || no "empty deps/build.txt"
[ ${#test_only[@]} -gt 0 ] || no "deps/test.txt adds nothing to deps/build.txt"

# Stages (logical lines: continuation backslashes joined, comments dropped)
joined=$(grep -v '^[[:space:]]*#' "$df" | sed -e ':a' -e '/\\$/N; s/\\\n/ /; ta')
build_stage=$(echo "$joined" | awk '/^FROM /{n++} n==1')
run_stage=$(echo "$joined" | awk '/^FROM /{n++} n==2')
[ "$(echo "$joined" | grep -c '^FROM debian:12-slim')" = 2 ] || no "expected two stages FROM debian:12-slim"

# 1. build stage: the build packages only
echo "$build_stage" | grep -q '^COPY deps/' || no "build stage does not copy deps/"
echo "$build_stage" | grep -Eq '^RUN .*\bsh scripts/deps\.sh build( |$|&)' || no "build stage does not run 'sh scripts/deps.sh build'"
echo "$build_stage" | grep -Eq 'scripts/deps\.sh +test' && no "build stage installs the test packages (deps.sh test)"
if echo "$build_stage" | grep -Eq 'apt-get +install|apt +install|dpkg +-i'; then
  no "build stage installs packages outside scripts/deps.sh"
fi
for p in "${test_only[@]}"; do
  echo "$build_stage" | grep -E '^RUN ' | grep -qw -- "$p" && no "build stage names test package $p"
done
grep -q 'deps/build.txt' "$root/scripts/deps.sh" || no "scripts/deps.sh does not read deps/build.txt"

# 2. no exec-bit dependence: a script is run as "sh FILE" / "bash FILE", never as "FILE"
direct='(^|&&|;|\|\||\|)[[:space:]]*([A-Z_]+=[^ ]+ +)*(\./)?[A-Za-z0-9_.-]+(/[A-Za-z0-9_.-]+)*\.sh\b'
echo "$joined" | grep -E '^RUN ' | sed 's/^RUN //' | grep -Eq "$direct" && no "a RUN line runs a script by its exec bit: $(echo "$joined" | grep -E '^RUN ' | sed 's/^RUN //' | grep -E "$direct" | head -1)"
mk=$(grep -P '^\t' "$root/Makefile" | sed -e 's/^\t[@+-]*//')
echo "$mk" | grep -Eq "$direct" && no "a Makefile recipe runs a script by its exec bit: $(echo "$mk" | grep -E "$direct" | head -1)"

# 3. stripped binaries
inst=$(echo "$build_stage" | grep -oE 'install +(-[a-z]+ +[0-9]* *)*-s( +-[a-z]+ +[0-9]+)* +build/flexascentd +build/flexascent +[^ ]+' | head -1)
if [ -z "$inst" ]; then
  no "build stage does not 'install -s' build/flexascentd build/flexascent"
else
  dest=${inst##* }; dest=${dest%/}
  echo "$run_stage" | grep -Eq "^COPY --from=build +$dest/flexascentd +$dest/flexascent +/usr/local/bin/" \
    || no "runtime stage does not copy the stripped binaries from $dest/"
  tmpd=$(mktemp -d); trap 'rm -rf "$tmpd"' EXIT
  if [ -x "$root/$BUILD/flexascentd" ] && install -s -m 0755 "$root/$BUILD/flexascentd" "$tmpd/"; then
    readelf -S "$tmpd/flexascentd" | grep -Eq '\.(symtab|debug_info)\b' && no "install -s left symbols or debug info"
  fi
fi

# 4. runtime packages
rt=$(echo "$run_stage" | sed -n 's/^ARG RUNTIME_PACKAGES="\(.*\)"/\1/p')
[ -n "$rt" ] || no "no ARG RUNTIME_PACKAGES in the runtime stage"
echo "$run_stage" | grep -Eq 'apt-get install .*\$RUNTIME_PACKAGES' || no "runtime stage does not install \$RUNTIME_PACKAGES"
n_install=$(echo "$run_stage" | grep -oE 'apt-get install' | wc -l)
[ "$n_install" = 1 ] || no "runtime stage has $n_install apt-get install commands (want 1)"
allowed=()
for p in "${build_pkgs[@]}"; do
  case $p in
    *-dev)
      deps=$(dpkg-query -W -f='${Depends}' "$p" 2>/dev/null) || { no "$p is not installed here (make deps)"; continue; }
      for d in $(echo "$deps" | tr ',|' '\n\n' | sed -e 's/(.*)//' -e 's/:any//' -e 's/[[:space:]]//g'); do allowed+=("$d"); done ;;
    build-essential|pkg-config) ;;            # the toolchain: never in the runtime image
    *) allowed+=("$p") ;;
  esac
done
echo "$run_stage" | grep -Eq '^HEALTHCHECK .*CMD +curl ' && allowed+=(curl)
for p in $rt; do
  printf '%s\n' "${allowed[@]}" | grep -qx "$p" || no "runtime package $p is neither in deps/build.txt, nor a dependency of a -dev package there, nor the HEALTHCHECK's curl"
done

# 5. shared libraries of the binaries
for bin in "$root/$BUILD/flexascentd" "$root/$BUILD/flexascent"; do
  [ -x "$bin" ] || { no "$bin missing (build first)"; continue; }
  for lib in $(readelf -d "$bin" | awk '/NEEDED/{gsub(/[][]/,"",$5); print $5}'); do
    path=$("$ldconfig" -p | awk -v l="$lib" '$1 == l {print $NF; exit}')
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

# 6. the user: fixed ids in the system range, no useradd warning
sys_max=$(awk '$1 == "SYS_UID_MAX" {print $2}' /etc/login.defs 2>/dev/null); sys_max=${sys_max:-999}
sys_min=$(awk '$1 == "SYS_UID_MIN" {print $2}' /etc/login.defs 2>/dev/null); sys_min=${sys_min:-100}
ga=$(echo "$run_stage" | grep -oE 'groupadd [^&;]*' | head -1)
ua=$(echo "$run_stage" | grep -oE 'useradd [^&;]*' | head -1)
gid=$(echo "$ga" | grep -oE '(--gid|-g) +[0-9]+' | grep -oE '[0-9]+$')
uid=$(echo "$ua" | grep -oE '(--uid|-u) +[0-9]+' | grep -oE '[0-9]+$')
ugid=$(echo "$ua" | grep -oE '(--gid|-g) +[0-9]+' | grep -oE '[0-9]+$')
echo "$ga" | grep -Eq -- '(--system|-r)\b' || no "groupadd without --system: $ga"
echo "$ua" | grep -Eq -- '(--system|-r)\b' || no "useradd without --system: $ua"
ids=1
if [ -z "$uid" ] || [ -z "$gid" ]; then
  ids=0
  no "no fixed uid and gid (useradd --uid N, groupadd --gid N): '$ua' '$ga'"
else
  for id in "$uid" "$gid"; do
    [ "$id" -ge "$sys_min" ] && [ "$id" -le "$sys_max" ] || no "id $id outside the system range $sys_min-$sys_max (useradd warns)"
  done
  [ "$ugid" = "$gid" ] || no "useradd --gid ${ugid:-none} is not the group's $gid"
  echo "$run_stage" | grep -Eq "^USER +$uid:$gid *$" || no "USER is not $uid:$gid"
  echo "$run_stage" | grep -Eq "install -d -o $uid -g $gid .*/var/lib/flexascent" || no "the data directory is not owned by $uid:$gid"
fi

# 7. the container
echo "$run_stage" | grep -Eq '^USER +(root|0)(:| |$)' && no "USER is root"
echo "$run_stage" | grep -Eq '^EXPOSE +8080' || no "no EXPOSE 8080"
echo "$run_stage" | grep -Eq '^HEALTHCHECK .*CMD +curl .*8080/health' || no "no curl HEALTHCHECK on /health"
echo "$run_stage" | grep -Eq '^VOLUME ' || no "no VOLUME"
vol=$(echo "$run_stage" | sed -n 's/^VOLUME \["\(.*\)"\]/\1/p')
echo "$run_stage" | grep -E '^ENTRYPOINT' | grep -q '"0.0.0.0:8080"' || no "ENTRYPOINT does not listen on 0.0.0.0:8080"
echo "$run_stage" | grep -E '^ENTRYPOINT' | grep -q "\"--data\", \"$vol\"" || no "--data is not the VOLUME ($vol)"

# 8. the ignore file
ign=$root/.dockerignore
if [ ! -f "$ign" ]; then no ".dockerignore missing at the root of the build context"; else
  for must in .git build var; do grep -qx "$must" "$ign" || no ".dockerignore does not keep $must out"; done
  for src in $(echo "$joined" | grep -E '^COPY ' | grep -v -- '--from=' | awk '{for (i = 2; i < NF; i++) print $i}'); do
    top=${src%%/*}
    grep -qxF "$top" "$ign" && no ".dockerignore keeps out $src, which the Dockerfile copies"
  done
fi
ls "$root"/docker/*.dockerignore >/dev/null 2>&1 && no "a per-Dockerfile ignore file (BuildKit reads it instead of .dockerignore)"

# 9. compose and the token
if [ ! -f "$compose" ]; then no "docker/compose.yaml missing"; else
  grep -q 'dockerfile: docker/Dockerfile' "$compose" || no "compose.yaml does not build docker/Dockerfile"
  grep -Eq '^ +context: +\.\.$' "$compose" || no "compose.yaml's build context is not the repository root"
  tfile=$(sed -n 's/^#* *file: *\(.*\)$/\1/p' "$compose" | head -1)
  case $tfile in
    /*) case $tfile in "$root"/*) no "the token file $tfile is inside the repository" ;; esac ;;
    "") no "compose.yaml names no token file" ;;
    *) no "the token file $tfile is relative to docker/ (inside the build context)" ;;
  esac
  sname=$(sed -n 's/^#* *\([a-z_]*\):$/\1/p' "$compose" | grep token | head -1)
  grep -Eq -- "--token-file\", \"/run/secrets/$sname\"" "$compose" || no "--token-file does not read /run/secrets/$sname"
  [ $ids = 1 ] && { grep -Eq "chown $uid:$gid $tfile" "$compose" || no "compose.yaml's token set-up does not chown $tfile to $uid:$gid"; }
fi

# 10. the bind-mount case, with the built daemon as the image's uid (as root) or as oneself
if [ -x "$root/$BUILD/flexascentd" ] && [ $ids = 1 ]; then
  tmpb=$(mktemp -d /tmp/fa-docker.XXXXXX)
  if [ "$(id -u)" = 0 ]; then
    as=(setpriv --reuid="$uid" --regid="$gid" --clear-groups); want="chown -R $uid:$gid $tmpb/host"
    chmod 0755 "$tmpb"; mkdir -m 0755 "$tmpb/host"                       # root's, like a bind mount
  else
    as=(); want="chown -R $(id -u):$(id -g) $tmpb/host"
    mkdir -m 0555 "$tmpb/host"                                           # not writable by anyone
  fi
  timeout 10 "${as[@]}" "$root/$BUILD/flexascentd" --listen 127.0.0.1:9 --data "$tmpb/host" >"$tmpb/log" 2>&1
  rc=$?
  if [ $rc = 0 ] || [ $rc = 124 ]; then no "an unwritable data directory: the daemon did not exit at once (rc $rc)"
  elif ! grep -qF "$want" "$tmpb/log"; then no "an unwritable data directory: the message does not say '$want': $(head -c 300 "$tmpb/log")"; fi
  # chowned (or made writable), it serves
  if [ "$(id -u)" = 0 ]; then chown "$uid:$gid" "$tmpb/host"; else chmod 0700 "$tmpb/host"; fi
  port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1]); s.close()')
  # on one CPU of its mask (a container's --cpuset-cpus), with no --workers: one worker
  cpu=$(taskset -cp $$ | sed 's/.*: *//; s/[-,].*//')
  taskset -c "$cpu" "${as[@]}" "$root/$BUILD/flexascentd" --listen "127.0.0.1:$port" --data "$tmpb/host" >"$tmpb/log2" 2>&1 &
  dpid=$!
  served=""
  for _ in $(seq 1 50); do curl -fs -m 1 -o "$tmpb/health.json" "http://127.0.0.1:$port/health" && { served=1; break; }; sleep 0.1; done
  kill -TERM "$dpid" 2>/dev/null; wait "$dpid" 2>/dev/null
  if [ -z "$served" ]; then no "a chowned data directory: the daemon did not serve /health: $(head -c 300 "$tmpb/log2")"
  else
    w=$(jq -r .workers "$tmpb/health.json")
    [ "$w" = 1 ] || no "on one CPU (taskset -c $cpu) the default --workers is $w, not 1"
  fi
  rm -rf "$tmpb"
fi

[ $bad = 0 ] && echo "docker: the Dockerfile agrees with deps/build.txt (${#build_pkgs[@]} packages; runtime: $rt; user $uid:$gid)"
exit $bad
