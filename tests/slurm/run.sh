#!/usr/bin/env bash
# Slurm suite: a single-node Slurm cluster from Debian's packages (munge, slurmctld, slurmd),
# with its own configuration, key, sockets and state under a temporary directory, on
# the host name's loopback address with free ports; scripts/slurm/submit.sh runs a campaign as a job array of 3
# shards and a dependent merge; the merged result must equal the one-process result (apart
# from timing).  Every daemon is stopped by its PID at the end; every wait is bounded.
# Runs as root (SlurmUser=root, as in CI); as another user the daemons run as that user
# (docs/campaign.md "Slurm").  Ends with "N passed, N failed".
set -u
# munged, mungekey, slurmctld and slurmd live in /usr/sbin, which a user's login PATH lacks
PATH=$PATH:/usr/sbin:/sbin
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../lib.sh"
FA="$FA_BIN/flexascent"
root=$FA_ROOT
T=$(mktemp -d /tmp/fa-slurm.XXXXXX)
pids=()

stop_all() {
  local p i
  kill_ours TERM "${pids[@]}"   # ours only (a PID may be reused)
  for i in $(seq 50); do # 5 s for a clean exit, then SIGKILL
    local alive=0
    for p in "${pids[@]}"; do is_ours "$p" && alive=1; done
    [ $alive -eq 0 ] && break
    sleep 0.1
  done
  kill_ours 9 "${pids[@]}"
  pids=()
}
cleanup() { stop_all; rm -rf "$T"; }
trap cleanup EXIT

# wait_for SECONDS CMD... : poll every 0.2 s until CMD succeeds; returns 1 when SECONDS have
# passed (a deadline, not a count: sinfo or squeue can take seconds each when a daemon is
# down) or when one of the cluster's daemons has exited
wait_for() {
  local end=$(( $(date +%s) + $1 )) p; shift
  while [ "$(date +%s)" -lt "$end" ]; do
    "$@" >/dev/null 2>&1 && return 0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null || { echo "wait_for: daemon $p exited" >&2; return 1; }; done
    sleep 0.2
  done
  return 1
}
# every client call is cut off after 10 s (they retry for long against a controller that is down)
sinfo() { timeout 10 env sinfo "$@"; }
squeue() { timeout 10 env squeue "$@"; }
scontrol() { timeout 10 env scontrol "$@"; }
dump_logs() { for f in "$T"/log/*.log; do echo "---- $f"; tail -n 20 "$f"; done; }

[ -x "$FA" ] || { fail "binary" "$FA missing (make first)"; summary; exit 1; }
for b in munged mungekey slurmctld slurmd sbatch squeue sinfo ss; do
  command -v $b >/dev/null 2>&1 || { fail "$b installed" "missing: make deps installs munge, slurmctld, slurmd, slurm-client, iproute2"; }
done
[ "$FAIL" -eq 0 ] || { summary; exit 1; }

user=$(id -un)
node=$(hostname -s)
mkdir -p "$T/munge" "$T/log" "$T/state" "$T/spool" "$T/out" "$T/run"
chmod 700 "$T/munge"

# ---- munge: its own key, socket, pid, seed and log files ----------------------------------
mungekey --create --keyfile="$T/munge/munge.key" --force >/dev/null 2>&1 \
  || dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 2>/dev/null
chmod 400 "$T/munge/munge.key"
sock="$T/munge/munge.socket.2"
munged --foreground --force --socket="$sock" --key-file="$T/munge/munge.key" \
  --pid-file="$T/munge/munged.pid" --seed-file="$T/munge/munged.seed" \
  --log-file="$T/log/munged.log" --num-threads=2 >"$T/log/munged.out" 2>&1 &
pids+=($!)
if wait_for 10 test -S "$sock" && wait_for 10 sh -c "munge --socket='$sock' -n | unmunge --socket='$sock'"; then
  ok "munged answers on its own socket"
else
  fail "munged answers on its own socket" "$(tail -5 "$T/log/munged.log" 2>/dev/null)"; summary; exit 1
fi

# slurmctld binds to the address its host name resolves to (NoCtldInAddrAny, loopback only),
# and slurmd initialises a cgroup plugin: say so at once rather than wait for a cluster that
# cannot start
# (a Debian install lists the host name as 127.0.1.1, this kind of machine as 127.0.0.1: the
# cluster uses whichever loopback address it is)
lo=$(getent ahostsv4 "$node" 2>/dev/null | awk 'NR == 1 {print $1}')
if [ -z "$lo" ]; then
  fail "the host name resolves" "getent ahostsv4 $node finds nothing: slurmctld binds to its host name's address (a Debian install lists it in /etc/hosts as 127.0.1.1 $node)"
  summary; exit 1
fi
case $lo in
  127.*) ;;
  *) fail "the host name is a loopback address" "$node resolves to $lo: slurmctld would listen there, and this suite keeps the cluster on loopback"; summary; exit 1 ;;
esac
if ! mountpoint -q /sys/fs/cgroup 2>/dev/null; then
  fail "a cgroup file system on /sys/fs/cgroup" "slurmd needs one (a booted Debian has it from systemd; a chroot must mount it)"
  summary; exit 1
fi

# ---- slurm.conf: loopback, free ports, state and spool under $T -----------------------------
ctl_port=$(free_port); d_port=$(free_port)
while [ "$d_port" = "$ctl_port" ]; do d_port=$(free_port); done
export SLURM_CONF="$T/slurm.conf"
cat > "$SLURM_CONF" <<EOF
ClusterName=fatest
SlurmctldHost=$node($lo)
SlurmctldPort=$ctl_port
SlurmdPort=$d_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/run/slurmctld.pid
SlurmdPidFile=$T/run/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=300
NodeName=$node NodeAddr=$lo NodeHostname=$node CPUs=$(nproc) State=UNKNOWN
PartitionName=fatest Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -i -f "$SLURM_CONF" >"$T/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N "$node" >"$T/log/slurmd.out" 2>&1 &
pids+=($!)
node_idle() { sinfo -h -N -n "$node" -o %t | grep -qE '^(idle|mix)'; }
if wait_for 60 node_idle; then
  ok "slurmctld and slurmd up, node $node idle"
else
  fail "slurmctld and slurmd up, node $node idle" "$(sinfo -N 2>&1 | head -3)"; dump_logs; summary; exit 1
fi
# loopback only: each daemon's port is bound to the loopback address $lo and to nothing else
for port in $ctl_port $d_port; do
  binds=$(ss -Hltn | awk '{print $4}' | grep -E ":$port\$" | sort -u | tr '\n' ' ')
  if [ "$binds" = "$lo:$port " ]; then ok "port $port is bound to $lo only"
  else fail "port $port is bound to $lo only" "bound to: $binds"; fi
done

# ---- a campaign: one process, then a job array of 3 shards and a merge ----------------------
"$FA" example rigid > "$T/rigid.json"
jq '{name: "slurm", base: ., seed: 5, azimuths: [80, 100],
     members: {synthetic: {count: 5, seed: 9}}, outputs: {worst: 2, flights: [7], bootstrap: 200}}' \
  "$T/rigid.json" > "$T/campaign.json"
"$FA" campaign "$T/campaign.json" -j2 -o "$T/one.json"
check_jq "the one-process run has 10 members" "$T/one.json" '.members | length == 10'

ids=$(FLEXASCENT="$FA" bash "$root/scripts/slurm/submit.sh" "$T/campaign.json" 3 "$T/out" --partition=fatest 2>"$T/log/submit.err")
array=${ids%% *}; merge=${ids##* }
if [ -n "$array" ] && [ -n "$merge" ] && [ "$array" != "$merge" ]; then
  ok "submit.sh queued the array ($array) and the merge ($merge)"
else
  fail "submit.sh queued the array and the merge" "$(cat "$T/log/submit.err")"; dump_logs; summary; exit 1
fi
dep=$(squeue -h -j "$merge" -o %E 2>/dev/null)
case "$dep" in *afterok:"$array"*|"") ok "the merge depends on the array (afterok)" ;;
  *) fail "the merge depends on the array (afterok)" "dependency '$dep'" ;; esac
done_jobs() { [ -z "$(squeue -h -j "$array,$merge" -o %i 2>/dev/null)" ]; }
if wait_for 300 done_jobs && wait_for 10 test -s "$T/out/result.json"; then
  ok "the array and the merge finished"
else
  fail "the array and the merge finished" "$(squeue 2>&1 | head -5)"; dump_logs; ls "$T/out"
fi
check "three shard files" test -s "$T/out/shard-0.json" -a -s "$T/out/shard-1.json" -a -s "$T/out/shard-2.json"
check_jq "shard 2 holds members 2, 5, 8" "$T/out/shard-2.json" '[.members[].index] == [2, 5, 8] and .shard == {index: 2, count: 3}'
REPRO='del(.timing) | del(.flights[]?.result.summary.solver.wall_seconds)'
if [ -s "$T/out/result.json" ] && cmp -s <(jq -S "$REPRO" "$T/one.json") <(jq -S "$REPRO" "$T/out/result.json"); then
  ok "the merged Slurm result equals the one-process result"
else
  fail "the merged Slurm result equals the one-process result" \
    "$(diff <(jq -S "$REPRO" "$T/one.json") <(jq -S "$REPRO" "$T/out/result.json" 2>&1) | head -c 400)"
fi
check_jq "the merged result has the statistics of all 10 members" "$T/out/result.json" \
  '.statistics.members == 10 and .statistics.availability.n == 10 and (has("shard") | not)'
check "the array tasks' logs are empty of errors" sh -c "! grep -l -iE 'error|flexascent:' $T/out/slurm-*.out"

# ---- a failing shard: the merge never runs (afterok), no result is written -------------------
cat > "$T/failing-fa.sh" <<EOF
#!/bin/sh
# flexascent, except that shard 1 fails
case " \$* " in *" --shard 1/"*) echo "shard 1 fails on purpose" >&2; exit 1 ;; esac
exec "$FA" "\$@"
EOF
chmod +x "$T/failing-fa.sh"
ids=$(FLEXASCENT="$T/failing-fa.sh" bash "$root/scripts/slurm/submit.sh" "$T/campaign.json" 3 "$T/out2" --partition=fatest 2>>"$T/log/submit.err")
array=${ids%% *}; merge=${ids##* }
merge_gone() { [ -z "$(squeue -h -j "$array,$merge" -o %i 2>/dev/null)" ]; }
if wait_for 120 merge_gone; then ok "the failed array ended and the merge left the queue"
else fail "the failed array ended and the merge left the queue" "$(squeue 2>&1 | head -5)"; fi
check "no result from a failed shard" test ! -e "$T/out2/result.json"
check "the other shards were written" test -s "$T/out2/shard-0.json" -a -s "$T/out2/shard-2.json"
state=$(scontrol show job "$merge" 2>/dev/null | grep -o 'JobState=[A-Z_]*')
case "$state" in JobState=CANCELLED) ok "the merge was cancelled, not run ($state)" ;;
  *) fail "the merge was cancelled, not run" "$state" ;; esac

stop_all
alive=0
for f in "$T/run/slurmctld.pid" "$T/run/slurmd.pid" "$T/munge/munged.pid"; do
  [ -s "$f" ] && kill -0 "$(cat "$f")" 2>/dev/null && alive=1
done
check "every daemon stopped" test $alive -eq 0
summary
