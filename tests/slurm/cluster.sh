#!/usr/bin/env bash
# Throwaway single-node Slurm cluster for tests (no systemd needed).
#
#   tests/slurm/cluster.sh start DIR   # DIR: an empty (or new) folder the caller owns
#   tests/slurm/cluster.sh stop  DIR
#
# `start` writes DIR/slurm.conf, starts munged (own key + socket, under DIR),
# slurmctld and slurmd in the background (own session, stdio redirected to log
# files, so a caller that captures our stdout/stderr, e.g. Rust's
# Command::output(), is not kept waiting), and waits (default 60 s,
# env SLURM_TEST_TIMEOUT) until `sinfo` shows the node idle. On failure it
# prints the daemon logs to stderr, stops what it started and exits non-zero.
#
# Contract with the caller: the script does NOT change the caller's
# environment. On success its LAST line of stdout is exactly
#     export SLURM_CONF=DIR/slurm.conf
# (DIR made absolute). The caller must set SLURM_CONF=DIR/slurm.conf in the
# environment of every sbatch/squeue/sinfo/scancel it runs (a Rust test does
# `.env("SLURM_CONF", dir.join("slurm.conf"))`; a shell can `eval` the line).
# Without it the clients try a DNS SRV lookup and die with
# "Could not establish a configuration source".
#
# `stop` cancels all jobs, kills the daemons whose pids are in DIR/*.pid,
# waits for them to exit (SIGKILL after 20 s) and removes the short run
# folder under /tmp that `start` makes when DIR is too long for unix sockets.
# It is safe to call twice or after a failed start. DIR itself is left for the
# caller to delete (it holds the logs).
#
# Ports: slurmctld/slurmd listen on two free TCP ports picked at start
# (env SLURM_TEST_CTLD_PORT / SLURM_TEST_SLURMD_PORT to force them), so two
# test clusters (or a real Slurm) on one machine do not collide.
# Must run as root (SlurmUser=root; slurmd must run as root anyway).
#
# Notes for tests: `sbatch --wait` polls every ~10 s (a 2 s job returns after
# ~10 s) and returns the HIGHEST exit code of the array's tasks (1 for a task
# killed by a signal or time limit). A job that cannot launch is requeued held
# and `sbatch --wait` then never returns: put a timeout around it. Pass
# --chdir=DIR and --output=... explicitly (default output: slurm-%A_%a.out in
# the submitting process's cwd; the --output folder must already exist).
set -euo pipefail

die() { echo "cluster.sh: $*" >&2; exit 1; }

usage() { die "usage: $0 start|stop DIR"; }

[ $# -eq 2 ] || usage
cmd=$1
mkdir -p "$2"
DIR=$(cd "$2" && pwd -P)
CONF=$DIR/slurm.conf
export SLURM_CONF=$CONF

for b in slurmctld slurmd munged sinfo scancel squeue; do
  command -v "$b" >/dev/null || die "$b not found: run tests/slurm/install.sh"
done

port_busy() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
free_port() {
  local p i
  for i in $(seq 1 200); do
    p=$(( 20000 + RANDOM % 40000 ))
    port_busy "$p" || { echo "$p"; return 0; }
  done
  die "no free port found"
}

pid_alive() { [ -n "${1:-}" ] && kill -0 "$1" 2>/dev/null; }

dump_logs() {
  local f
  for f in "$DIR"/log/*.log; do
    [ -f "$f" ] || continue
    echo "===== $f (last 60 lines) =====" >&2
    tail -n 60 "$f" >&2
  done
}

# Start a daemon in its own session, stdio to its log, pid into DIR/NAME.pid.
spawn() {
  local name=$1; shift
  setsid "$@" </dev/null >>"$DIR/log/$name.stdio.log" 2>&1 &
  echo $! >"$DIR/$name.pid"
}

# SIGTERM the named daemons, wait up to 20 s, then SIGKILL.
kill_and_wait() {
  local name pid t pids=()
  for name in "$@"; do
    [ -f "$DIR/$name.pid" ] || continue
    pid=$(cat "$DIR/$name.pid")
    if pid_alive "$pid"; then
      kill -TERM "$pid" 2>/dev/null || true
      pids+=("$name:$pid")
    fi
  done
  for t in $(seq 1 200); do
    local alive=0 np
    for np in "${pids[@]}"; do pid_alive "${np#*:}" && alive=1; done
    [ $alive -eq 0 ] && break
    sleep 0.1
  done
  for np in "${pids[@]}"; do
    if pid_alive "${np#*:}"; then
      echo "cluster.sh: ${np%%:*} (${np#*:}) ignored SIGTERM, killing" >&2
      kill -KILL "${np#*:}" 2>/dev/null || true
    fi
  done
  for name in "$@"; do rm -f "$DIR/$name.pid"; done
}

stop_cluster() {
  local name pid t
  if [ -f "$CONF" ] && [ -f "$DIR/slurmctld.pid" ] && pid_alive "$(cat "$DIR/slurmctld.pid")"; then
    scancel --quiet --user=root >/dev/null 2>&1 || true
    # give slurmd a few seconds to kill the steps (their slurmstepd processes
    # are not children of anything we track)
    for t in $(seq 1 20); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.5
    done
  fi
  # slurmd and slurmctld together (each takes ~2 s to exit), then munged
  kill_and_wait slurmd slurmctld
  kill_and_wait munged
  if [ -f "$DIR/rundir" ]; then
    rm -rf "$(cat "$DIR/rundir")"
    rm -f "$DIR/rundir"
  fi
}

start_cluster() {
  [ "$(id -u)" -eq 0 ] || die "must run as root"
  if [ -f "$DIR/slurmctld.pid" ] && pid_alive "$(cat "$DIR/slurmctld.pid")"; then
    die "a cluster is already running in $DIR"
  fi
  mkdir -p "$DIR/state" "$DIR/log" "$DIR/munge"
  chmod 700 "$DIR/munge"  # key, seed, pid

  local host node_addr ncpu mem_mb ctld_port slurmd_port sock
  host=$(hostname -s)
  # Do not rely on the hostname resolving: give the address explicitly.
  node_addr=127.0.0.1
  ncpu=$(nproc)
  # Half of the RAM (slurmd drains the node if RealMemory > what it sees).
  mem_mb=$(awk '/^MemTotal:/ { printf "%d", $2 / 1024 / 2 }' /proc/meminfo)
  ctld_port=${SLURM_TEST_CTLD_PORT:-$(free_port)}
  slurmd_port=${SLURM_TEST_SLURMD_PORT:-$(free_port)}
  [ "$ctld_port" != "$slurmd_port" ] || slurmd_port=$(free_port)

  # Unix socket paths must be < 108 bytes: munged's socket, and the sockets
  # slurmstepd creates in SlurmdSpoolDir (<host>_<jobid>.<stepid>; if that is
  # too long the job fails to launch, is requeued held, and `sbatch --wait`
  # never returns). If DIR is long, put both in a short folder under /tmp
  # (removed by `stop`).
  local rundir=$DIR
  if [ $(( ${#DIR} + ${#host} + 40 )) -gt 107 ]; then
    rundir=$(mktemp -d /tmp/slurmtest-run.XXXXXX)
    chmod 755 "$rundir"
    echo "$rundir" >"$DIR/rundir"
  fi
  mkdir -p "$rundir/spool" "$rundir/munge-run"
  chmod 755 "$rundir/munge-run"  # munged wants its socket dir world-executable
  sock=$rundir/munge-run/munge.socket
  if [ ! -f "$DIR/munge/munge.key" ]; then
    dd if=/dev/urandom of="$DIR/munge/munge.key" bs=1024 count=1 status=none
  fi
  chmod 600 "$DIR/munge/munge.key"

  cat >"$CONF" <<EOF
# Generated by tests/slurm/cluster.sh: throwaway single-node test cluster.
ClusterName=dfacs-test
SlurmctldHost=$host($node_addr)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# trust the node line below rather than the detected topology
SlurmdParameters=config_overrides
ReturnToService=2
MailProg=/bin/true
InactiveLimit=0
KillWait=5
MinJobAge=300
SlurmctldTimeout=30
SlurmdTimeout=60
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$rundir/spool
SlurmctldPidFile=$DIR/slurmctld.daemon.pid
SlurmdPidFile=$DIR/slurmd.daemon.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=$host NodeAddr=$node_addr NodeHostname=$host CPUs=$ncpu RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF

  trap 'echo "cluster.sh: start failed" >&2; dump_logs; stop_cluster; exit 1' ERR

  spawn munged munged --foreground --force \
    --key-file="$DIR/munge/munge.key" --socket="$sock" \
    --pid-file="$DIR/munge/munged.pid" --log-file="$DIR/log/munged.log" \
    --seed-file="$DIR/munge/munge.seed"
  local t
  for t in $(seq 1 50); do
    [ -S "$sock" ] && break
    pid_alive "$(cat "$DIR/munged.pid")" || break
    sleep 0.1
  done
  if [ ! -S "$sock" ]; then
    echo "cluster.sh: munged did not create $sock" >&2
    false
  fi

  spawn slurmctld slurmctld -D -c -f "$CONF"
  spawn slurmd slurmd -D -f "$CONF" -N "$host"

  local timeout=${SLURM_TEST_TIMEOUT:-60} deadline state=""
  deadline=$(( $(date +%s) + timeout ))
  while :; do
    for n in slurmctld slurmd munged; do
      if ! pid_alive "$(cat "$DIR/$n.pid")"; then
        echo "cluster.sh: $n exited during start" >&2
        false
      fi
    done
    state=$(sinfo -h -N -n "$host" -o '%T' 2>/dev/null || true)
    [ "$state" = idle ] && break
    if [ "$(date +%s)" -ge "$deadline" ]; then
      echo "cluster.sh: node not idle after ${timeout}s (state: '${state}')" >&2
      sinfo -N -l >&2 || true
      false
    fi
    sleep 0.25
  done
  trap - ERR
  echo "slurm test cluster up in $DIR (node $host, $ncpu CPUs, ports $ctld_port/$slurmd_port)" >&2
  echo "export SLURM_CONF=$CONF"
}

case $cmd in
  start) start_cluster ;;
  stop) stop_cluster ;;
  *) usage ;;
esac
