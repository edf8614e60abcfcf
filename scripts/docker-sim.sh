#!/usr/bin/env bash
# Maintainer tool: docker/Dockerfile replayed without a Docker engine (none runs on this
# project's machines), in chroots of a debootstrapped minbase Debian 12 (close to
# debian:12-slim).  Not run by `make test`; tests/server/check-docker.sh is the static check.
#
#   bash scripts/docker-sim.sh [--base DIR] [--mirror URL]
#
# As root, with Debian's debootstrap.  The build stage: a copy of the base, the build
# context's COPY sources (the committed HEAD, as a clone; .dockerignore'd paths never are
# copied by this Dockerfile) under WORKDIR, its RUN lines in order.  The runtime stage: a new
# copy, its ARG defaults in the environment, its RUN lines, the COPY --from=build files; then
# the ENTRYPOINT runs as its USER with its ENV, listening on a free loopback port instead of
# 0.0.0.0:8080 (an extra --listen after the image's: the last one counts), and is probed:
# /health (its workers), the example flown, a figure rendered (the fonts and GL libraries are
# there), no library missing (ldd), stripped binaries, no useradd warning; stopped by its PID.
# It prints what it measured and "docker-sim: passed" or "docker-sim: FAILED".
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
df=$root/docker/Dockerfile
base="" mirror=http://deb.debian.org/debian
while [ $# -gt 0 ]; do
  case $1 in
    --base) base=$2; shift 2 ;;
    --mirror) mirror=$2; shift 2 ;;
    *) echo "usage: bash scripts/docker-sim.sh [--base DIR] [--mirror URL]" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" = 0 ] || { echo "docker-sim: run as root" >&2; exit 2; }

work=$(mktemp -d /var/tmp/fa-dsim.XXXXXX)
mounted=() dpid=""
cleanup() {
  local i
  set +e
  [ -n "$dpid" ] && kill -TERM "$dpid" 2>/dev/null && wait "$dpid" 2>/dev/null
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do umount "${mounted[i]}" 2>/dev/null || umount -l "${mounted[i]}"; done
  rm -rf --one-file-system "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

if [ -z "$base" ] || [ ! -f "$base/etc/debian_version" ]; then
  base=${base:-$work/base}
  debootstrap --variant=minbase bookworm "$base" "$mirror" >"$work/debootstrap.log" 2>&1 || { tail "$work/debootstrap.log"; exit 1; }
fi

# the Dockerfile as logical lines, by stage
joined=$(grep -v '^[[:space:]]*#' "$df" | sed -e ':a' -e '/\\$/N; s/\\\n/ /; ta' | sed '/^[[:space:]]*$/d')
stage() { echo "$joined" | awk -v s="$1" '/^FROM /{n++} n==s'; }

new_root() {   # new_root NAME -> $ch
  ch=$work/$1
  cp -a "$base" "$ch"
  cp /etc/resolv.conf "$ch/etc/resolv.conf"
  mount -t proc proc "$ch/proc"; mounted+=("$ch/proc")
  mount -t tmpfs -o mode=1777 tmp "$ch/tmp"; mounted+=("$ch/tmp")
}

# replay STAGE-NUMBER in $ch: WORKDIR, COPY (context or --from=build), ARG, ENV, RUN
replay() {
  local n=$1 wd=/ kind rest envs=() line
  while IFS= read -r line; do
    kind=${line%% *}; rest=${line#* }
    case $kind in
      FROM) ;;
      WORKDIR) wd=$rest; mkdir -p "$ch$wd" ;;
      ARG) [[ $rest == *=* ]] && { local v=${rest#*=}; v=${v#\"}; v=${v%\"}; envs+=("${rest%%=*}=$v"); } ;;
      ENV) ;;   # the runtime ENV is applied when the entrypoint runs
      COPY)
        local args=($rest) from="" dest src s
        if [[ ${args[0]} == --from=* ]]; then from=${args[0]#--from=}; args=("${args[@]:1}"); fi
        dest=${args[-1]}
        [[ $dest == /* ]] || dest=$wd/$dest
        for s in "${args[@]:0:${#args[@]}-1}"; do
          if [ -n "$from" ]; then src=$work/$from$s; else src=$work/context/${s%/}; fi
          if [ -d "$src" ]; then mkdir -p "$ch$dest"; cp -a "$src/." "$ch$dest/"
          elif [[ $dest == */ ]]; then mkdir -p "$ch$dest"; cp -a "$src" "$ch$dest"
          else mkdir -p "$(dirname "$ch$dest")"; cp -a "$src" "$ch$dest"; fi
        done ;;
      RUN)
        echo "  RUN ${rest:0:100}"
        chroot "$ch" /usr/bin/env -i PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
          HOME=/root "${envs[@]}" /bin/sh -c "cd '$wd' && $rest" >>"$work/stage$n.log" 2>&1 \
          || { echo "FAIL: stage $n: RUN $rest"; tail -20 "$work/stage$n.log"; return 1; } ;;
      USER|VOLUME|EXPOSE|HEALTHCHECK|STOPSIGNAL|ENTRYPOINT|CMD) ;;
      *) echo "docker-sim: instruction $kind not simulated" >&2; return 1 ;;
    esac
  done < <(stage "$n")
}

git clone -q "$root" "$work/context"
t0=$(date +%s)
echo "== build stage"
new_root build
replay 1
echo "   build stage in $(( $(date +%s) - t0 )) s"
t0=$(date +%s)
echo "== runtime stage"
new_root runtime
replay 2
echo "   runtime stage in $(( $(date +%s) - t0 )) s; image tree $(du -sm --exclude=proc --exclude=tmp "$ch" | cut -f1) MB (base $(du -sm "$base" | cut -f1) MB)"

bad=0
no() { echo "FAIL docker-sim: $*"; bad=1; }
grep -iE '^(useradd|groupadd|adduser|addgroup).*warn' "$work/stage2.log" && no "the user set-up warned"
echo "   $(chroot "$ch" id flexascent)"
rs=$(stage 2)
user=$(echo "$rs" | sed -n 's/^USER //p')
envs=($(echo "$rs" | sed -n 's/^ENV //p'))
entry=$(echo "$rs" | sed -n 's/^ENTRYPOINT //p' | jq -r '.[]')
mapfile -t entry_argv <<<"$entry"
for b in /usr/local/bin/flexascentd /usr/local/bin/flexascent; do
  chroot "$ch" ldd "$b" | grep -q 'not found' && no "$b: $(chroot "$ch" ldd "$b" | grep 'not found' | tr '\n' ' ')"
  readelf -S "$ch$b" | grep -Eq '\.(symtab|debug_info)' && no "$b is not stripped"
done
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1]); s.close()')
chroot --userspec="$user" "$ch" /usr/bin/env -i PATH=/usr/local/bin:/usr/bin:/bin "${envs[@]}" \
  "${entry_argv[@]}" --listen "127.0.0.1:$port" >"$work/daemon.log" 2>&1 &
dpid=$!
up=""
for _ in $(seq 1 50); do curl -fs -m 1 -o "$work/health.json" "http://127.0.0.1:$port/health" && { up=1; break; }; sleep 0.1; done
if [ -z "$up" ]; then no "the entrypoint did not serve /health: $(tail -3 "$work/daemon.log")"; else
  echo "   entrypoint as USER $user: /health $(jq -c '{status, workers, store}' "$work/health.json")"
  curl -s "http://127.0.0.1:$port/processes/flight" | jq '.example' >"$work/job.json"
  code=$(curl -s -m 120 -o "$work/result.json" -w '%{http_code}' -H 'Content-Type: application/json' \
    --data @"$work/job.json" "http://127.0.0.1:$port/processes/flight/execution")
  [ "$code" = 200 ] && jq -e '.format == "flexascent-result"' "$work/result.json" >/dev/null || no "flying the example: $code"
  id=$(curl -s "http://127.0.0.1:$port/jobs" | jq -r '.jobs[0].jobID')
  code=$(curl -s -o "$work/fig.png" -w '%{http_code}' "http://127.0.0.1:$port/jobs/$id/figures/bending.png")
  [ "$code" = 200 ] && [ "$(head -c 8 "$work/fig.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] \
    && echo "   the example flew; bending.png $(stat -c %s "$work/fig.png") bytes" || no "figure: $code"
  owner=$(stat -c %u:%g "$ch/var/lib/flexascent/jobs.db" 2>/dev/null || echo none)
  [ "$owner" = "$user" ] || no "the store is owned by $owner, not $user"
fi
kill -TERM "$dpid"; wait "$dpid" || no "the daemon exited $? on SIGTERM"; dpid=""
for b in flexascentd flexascent; do
  echo "   $b: $(stat -c %s "$ch/usr/local/bin/$b") bytes stripped, $(stat -c %s "$work/build/src/build/$b") unstripped"
done
[ $bad = 0 ] && echo "docker-sim: passed" || echo "docker-sim: FAILED"
exit $bad
