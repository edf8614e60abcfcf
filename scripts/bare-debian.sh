#!/usr/bin/env bash
# Maintainer tool: the README's quick start on a bare Debian 12, verbatim, as a new user would
# meet it.  Not run by `make test` (it downloads ~1.5 GB of packages and takes an hour).
#
#   bash scripts/bare-debian.sh [--mirror URL] [--base DIR] [--keep] [--only root|user]
#
# As root, with Debian's package debootstrap (apt-get install debootstrap):
#  1. debootstrap --variant=minbase bookworm plus git and ca-certificates (no make, no
#     compiler) into a base directory (--base DIR reuses one made by an earlier run), with the
#     bookworm, bookworm-updates and bookworm-security suites a Debian install has;
#  2. for each case, a fresh copy of the base (plus the /etc/hosts an install writes): "root"
#     (the commands run as root) and "user" (as user fa, who may use sudo without a password;
#     sudo is installed for it), /proc, /sys (with the host's /sys/fs/cgroup, as systemd
#     mounts it on a booted machine), /dev, /dev/pts and a new /dev/shm mounted, the committed HEAD of this repository cloned
#     into the home directory;
#  3. the two commands of the README's quick-start block, read from the README itself, run in
#     the clone with a clean environment (env -i, plus HOME, PATH, USER, LOGNAME, SHELL as a
#     login gives): the first (the daemon) in the background in its own process group, probed
#     from here with GET /health and by flying the example (POST /processes/flight/execution
#     of the example GET /processes/flight offers), checked not to have installed a test
#     package, then stopped by its PID (SIGTERM to its group); the second (the tests) in the
#     foreground;
#  4. prints the wall time of each command and the test command's final result line, and
#     exits 0 only when both cases passed.
# The mounts are undone and the copies removed on any exit (--keep leaves the copies).  The
# chroot shares this machine's network: port 8080 must be free.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
mirror="" base="" keep=0 only=""
while [ $# -gt 0 ]; do
  case $1 in
    --mirror) mirror=$2; shift 2 ;;
    --base) base=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    --only) only=$2; shift 2 ;;
    *) echo "usage: bash scripts/bare-debian.sh [--mirror URL] [--base DIR] [--keep] [--only root|user]" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" = 0 ] || { echo "bare-debian: run as root (debootstrap, chroot, mount)" >&2; exit 2; }
command -v debootstrap >/dev/null || { echo "bare-debian: apt-get install debootstrap" >&2; exit 2; }
for t in curl jq git; do command -v $t >/dev/null || { echo "bare-debian: $t needed here" >&2; exit 2; }; done

# The mirror this machine's apt uses (deb822 sources first, then sources.list).
if [ -z "$mirror" ]; then
  mirror=$(awk '/^URIs:/ && $2 !~ /security/ {print $2; exit}' /etc/apt/sources.list.d/*.sources 2>/dev/null || true)
  [ -n "$mirror" ] || mirror=$(awk '$1 == "deb" && $0 !~ /security/ {print $2; exit}' /etc/apt/sources.list 2>/dev/null || true)
  [ -n "$mirror" ] || mirror=http://deb.debian.org/debian
fi
security=$(awk '/^URIs:/ && $2 ~ /security/ {print $2; exit}' /etc/apt/sources.list.d/*.sources 2>/dev/null || true)
[ -n "$security" ] || security=${mirror%/debian}/debian-security

# The quick start: the first ```sh block after "## Quick start", comments and blanks dropped.
mapfile -t cmds < <(awk '/^## Quick start/ {q=1} q && /^```sh/ {b=1; next} b && /^```/ {exit} b' "$root/README.md" \
  | sed -e 's/[[:space:]]*#.*//' -e '/^[[:space:]]*$/d')
[ ${#cmds[@]} = 2 ] || { echo "bare-debian: the README's quick start has ${#cmds[@]} commands, want 2: ${cmds[*]}" >&2; exit 2; }
run_cmd=${cmds[0]} test_cmd=${cmds[1]}
echo "bare-debian: mirror $mirror, security $security"
echo "bare-debian: README commands: [$run_cmd] [$test_cmd]"

work=$(mktemp -d /var/tmp/fa-bare.XXXXXX)
mounted=()      # mount points, in mount order
daemon_pid=""
cleanup() {
  local i p r
  set +e
  if [ -n "$daemon_pid" ] && kill -0 "$daemon_pid" 2>/dev/null; then
    kill -TERM -- "-$daemon_pid" 2>/dev/null; sleep 2; kill -KILL -- "-$daemon_pid" 2>/dev/null
  fi
  # anything still running inside a copy was started by this script: stop it by PID
  for p in /proc/[0-9]*; do
    r=$(readlink "$p/root" 2>/dev/null) || continue
    case $r in "$work"/*) kill -KILL "${p#/proc/}" 2>/dev/null ;; esac
  done
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do
    umount -R "${mounted[i]}" 2>/dev/null || umount -R -l "${mounted[i]}"
  done
  if [ $keep = 1 ]; then echo "bare-debian: kept $work"; else rm -rf --one-file-system "$work"; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

now() { date +%s; }
secs() { echo "$(( $(now) - $1 )) s"; }

# 1. the base system
t0=$(now)
if [ -n "$base" ] && [ -f "$base/etc/debian_version" ]; then
  echo "bare-debian: reusing the base system in $base"
else
  base=${base:-$work/base}
  echo "bare-debian: debootstrap --variant=minbase bookworm into $base"
  debootstrap --variant=minbase --include=git,ca-certificates bookworm "$base" "$mirror" >"$work/debootstrap.log" 2>&1 \
    || { tail -20 "$work/debootstrap.log"; exit 1; }
  cat >"$base/etc/apt/sources.list" <<EOF
deb $mirror bookworm main
deb $mirror bookworm-updates main
deb $security bookworm-security main
EOF
  echo "bare-debian: base system in $(secs "$t0")"
fi
for t in make cc gcc; do
  [ ! -e "$base/usr/bin/$t" ] || { echo "bare-debian: the base has /usr/bin/$t: not bare" >&2; exit 1; }
done

# 2. a case: copy, mounts, clone, user
prepare() {   # prepare NAME USER -> sets ch, home
  local name=$1 user=$2
  ch=$work/$name
  cp -a "$base" "$ch"
  cp /etc/resolv.conf "$ch/etc/resolv.conf"
  # what an installed Debian has and debootstrap does not write: without it "localhost" does
  # not resolve (chromedriver's client connects to localhost)
  # as the Debian installer writes it: localhost, and the machine's own name on 127.0.1.1
  # (slurmctld binds to its host name's address)
  [ -f "$ch/etc/hosts" ] || printf '127.0.0.1\tlocalhost\n127.0.1.1\t%s\n::1\t\tlocalhost ip6-localhost ip6-loopback\n' \
    "$(hostname -s)" >"$ch/etc/hosts"
  mount -t proc proc "$ch/proc"; mounted+=("$ch/proc")
  mount -t sysfs sys "$ch/sys"; mounted+=("$ch/sys")
  # the cgroup hierarchy a booted Debian has (systemd mounts it; slurmd needs it)
  if mountpoint -q /sys/fs/cgroup; then
    mount --rbind /sys/fs/cgroup "$ch/sys/fs/cgroup"; mount --make-rslave "$ch/sys/fs/cgroup"
    mounted+=("$ch/sys/fs/cgroup")
  fi
  mount --bind /dev "$ch/dev"; mounted+=("$ch/dev")
  mount --make-private "$ch/dev"     # what is mounted below it stays out of the host's /dev
  mount --bind /dev/pts "$ch/dev/pts"; mounted+=("$ch/dev/pts")
  mount -t tmpfs -o mode=1777,size=2g shm "$ch/dev/shm"; mounted+=("$ch/dev/shm")
  if [ "$user" = root ]; then
    home=/root
  else
    home=/home/$user
    # a sudo user: what an administrator sets up, before the README is opened
    chroot "$ch" env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin DEBIAN_FRONTEND=noninteractive \
      sh -c "apt-get update -q && apt-get install -y -q --no-install-recommends sudo" >"$work/$name-sudo.log" 2>&1 \
      || { tail -20 "$work/$name-sudo.log"; return 1; }
    chroot "$ch" useradd -m -s /bin/bash -G sudo "$user"
    echo "$user ALL=(ALL:ALL) NOPASSWD: ALL" >"$ch/etc/sudoers.d/$user"
    chmod 0440 "$ch/etc/sudoers.d/$user"
  fi
  git clone -q --no-hardlinks "$root" "$ch$home/flexascent"
  if [ "$user" != root ]; then chroot "$ch" chown -R "$user:$user" "$home/flexascent"; fi
}

# in NAME USER CMD: CMD in the clone, as USER, with a clean login-like environment
in_chroot() {
  local user=$1 cmd=$2 path=/usr/local/bin:/usr/bin:/bin
  [ "$user" = root ] && path=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
  chroot --userspec="$user:$user" "$ch" /usr/bin/env -i HOME="$home" PATH="$path" USER="$user" \
    LOGNAME="$user" SHELL=/bin/bash /bin/sh -c "cd \"\$HOME/flexascent\" && $cmd"
}

port_free() { ! curl -s -m 2 -o /dev/null http://127.0.0.1:8080/ ; }

results=()
run_case() {   # run_case NAME USER
  local name=$1 user=$2 t ok=1 line code
  echo "== $name: the README's commands as $user"
  prepare "$name" "$user" || { results+=("$name: set-up failed"); return 1; }
  port_free || { echo "bare-debian: something answers on 127.0.0.1:8080; stop it first" >&2; results+=("$name: port 8080 busy"); return 1; }

  # the run command, in the background in its own process group
  t=$(now)
  export ch home; export -f in_chroot
  setsid bash -c 'in_chroot "$0" "$1"' "$user" "$run_cmd" >"$work/$name-run.log" 2>&1 &
  daemon_pid=$!
  local up=""
  for _ in $(seq 1 1800); do          # building on a bare machine: up to 30 min
    if curl -fsS -m 2 -o "$work/$name-health.json" http://127.0.0.1:8080/health 2>/dev/null; then up=1; break; fi
    kill -0 "$daemon_pid" 2>/dev/null || break
    sleep 1
  done
  local t_run; t_run=$(secs "$t")
  if [ -z "$up" ]; then
    echo "FAIL $name: '$run_cmd' did not serve /health ($t_run)"; tail -30 "$work/$name-run.log"; ok=0
  else
    echo "  '$run_cmd': /health answered after $t_run: $(jq -c '{status, workers, store}' "$work/$name-health.json")"
    code=$(curl -s -m 10 -H 'Accept: text/html' -o "$work/$name-ui.html" -w '%{http_code}' http://127.0.0.1:8080/)
    if [ "$code" = 200 ] && grep -q '<title>.*flexascent' "$work/$name-ui.html"; then
      echo "  GET / serves the UI"
    else echo "FAIL $name: GET / answered $code"; ok=0; fi
    curl -s -m 10 http://127.0.0.1:8080/processes/flight | jq '.example' >"$work/$name-job.json"
    t=$(now)
    code=$(curl -s -m 120 -o "$work/$name-result.json" -w '%{http_code}' -H 'Content-Type: application/json' \
      --data @"$work/$name-job.json" http://127.0.0.1:8080/processes/flight/execution)
    if [ "$code" = 200 ] && jq -e '.format == "flexascent-result"' "$work/$name-result.json" >/dev/null 2>&1; then
      echo "  the example flew in $(secs "$t"): $(jq -c '.summary | {status, max_q_psf: (.max_q.value | floor), at_s: .max_q.time}' "$work/$name-result.json" 2>/dev/null)"
    else echo "FAIL $name: flying the example answered $code: $(head -c 300 "$work/$name-result.json")"; ok=0; fi
    local leaked=""
    for p in $(sh "$root/scripts/deps.sh" list test | grep -vxF -f <(sh "$root/scripts/deps.sh" list build)); do
      chroot "$ch" dpkg-query -W -f='${Status}\n' "$p" 2>/dev/null | grep -q "install ok installed" && leaked="$leaked $p"
    done
    if [ -z "$leaked" ]; then echo "  '$run_cmd' installed no test package"
    else echo "FAIL $name: '$run_cmd' installed test packages:$leaked"; ok=0; fi
  fi
  kill -TERM -- "-$daemon_pid" 2>/dev/null
  for _ in $(seq 1 100); do kill -0 "$daemon_pid" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "$daemon_pid" 2>/dev/null; then echo "FAIL $name: the daemon did not stop on SIGTERM"; ok=0; fi
  wait "$daemon_pid" 2>/dev/null; daemon_pid=""
  port_free || { echo "FAIL $name: port 8080 still answers after the stop"; ok=0; }

  # the test command
  t=$(now)
  in_chroot "$user" "$test_cmd" >"$work/$name-test.log" 2>&1
  local rc=$? t_test; t_test=$(secs "$t")
  line=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$work/$name-test.log" | tail -1)
  echo "  '$test_cmd': exit $rc after $t_test: ${line:-no result line}"
  if [ $rc != 0 ] || [ -z "$line" ]; then
    ok=0; grep -E '^ +(FAIL|not ok|[A-Za-z_]+ +[0-9]+ passed, [1-9])' "$work/$name-test.log" | head -30
    tail -15 "$work/$name-test.log"
  fi
  results+=("$name ($user): run command up in $t_run; test command $t_test, exit $rc: ${line:-no result line}")
  cp "$work/$name-run.log" "$work/$name-test.log" "$root/build/" 2>/dev/null || true
  [ $ok = 1 ]
}

status=0
mkdir -p "$root/build"
if [ -z "$only" ] || [ "$only" = root ]; then run_case root root || status=1; fi
if [ -z "$only" ] || [ "$only" = user ]; then run_case user fa || status=1; fi
echo "== bare Debian 12 (minbase + git, ca-certificates), README verbatim"
printf '  %s\n' "${results[@]}"
[ $status = 0 ] && echo "bare-debian: both cases passed" || echo "bare-debian: FAILED"
exit $status
