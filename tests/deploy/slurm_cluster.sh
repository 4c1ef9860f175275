# A one-node Slurm cluster of Debian 12's slurm-wlm + munge, started and stopped by PID, private to
# one directory: its own munge socket, ports, spool and state, so it touches no system service.
# Sourced by slurm_test.sh:  cluster_start DIR [CPUS]  ...  cluster_stop
# After cluster_start, SLURM_CONF points at DIR/slurm.conf (sbatch, scancel, scontrol use it, and
# jobs inherit it). The daemons talk over 127.0.0.1, whatever the host name resolves to.

# Seconds to wait for slurmctld + slurmd to report the node idle: both start in well under a second
# when the machine is idle; a loaded 2-core CI machine is given generous room.
CLUSTER_START_S=${CLUSTER_START_S:-60}
# Seconds each daemon gets to exit after SIGTERM before it is sent SIGKILL.
CLUSTER_STOP_S=${CLUSTER_STOP_S:-15}
# slurm.conf KillWait: seconds between Slurm's SIGTERM and SIGKILL of a job's processes at a time
# limit or scancel. The workers hand back at once and the scheduler's --stop-wait is shorter, so 20 s
# is room to spare; Slurm's default is 30.
CLUSTER_KILL_WAIT_S=${CLUSTER_KILL_WAIT_S:-20}
# How often a starting or stopping daemon is looked at (pid file, sinfo, kill -0): a short poll.
CLUSTER_POLL_S=${CLUSTER_POLL_S:-0.2}

# CPUs the node offers Slurm (SlurmdParameters=config_overrides: more than the machine has is
# allowed), so that the test's jobs run side by side on a 2-core machine.
CLUSTER_CPUS=${CLUSTER_CPUS:-4}

cluster_free_port() {  # a TCP port nobody listens on now
  python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])'
}

cluster_pids=()
cluster_start() {
  local dir=$1 cpus=${2:-$CLUSTER_CPUS} node ctld_port d_port
  node=$(hostname -s)
  mkdir -p "$dir/state" "$dir/spool" "$dir/munge" "$dir/log"
  chmod 755 "$dir/munge"  # clients reach the socket; the key inside is 0400
  ctld_port=$(cluster_free_port)
  d_port=$(cluster_free_port)
  # munge: a fresh key for this cluster only, its own socket
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$dir/munge/munge.key"
  munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.sock" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/seed" || return 1
  cluster_pids+=("$(cat "$dir/munge/munged.pid")")
  cat >"$dir/slurm.conf" <<EOF
ClusterName=soilsweeptest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.sock
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SlurmdParameters=config_overrides
KillWait=$CLUSTER_KILL_WAIT_S
MinJobAge=3600
InactiveLimit=0
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
  echo "# proctrack/linuxproc and task/none: no cgroups" >"$dir/cgroup.conf"
  export SLURM_CONF=$dir/slurm.conf
  slurmctld -i -f "$SLURM_CONF" || return 1
  _cluster_wait_pid "$dir/slurmctld.pid" || return 1
  slurmd -f "$SLURM_CONF" -N "$node" || return 1
  _cluster_wait_pid "$dir/slurmd.pid" || return 1
  local deadline=$((SECONDS + CLUSTER_START_S))
  until sinfo -h -n "$node" -o %t 2>/dev/null | grep -qx idle; do
    [ $SECONDS -lt $deadline ] || { echo "cluster: node $node not idle after ${CLUSTER_START_S} s" >&2; return 1; }
    sleep "$CLUSTER_POLL_S"
  done
}

_cluster_wait_pid() {  # _cluster_wait_pid PIDFILE: the daemon wrote its pid file; remember the PID
  local deadline=$((SECONDS + CLUSTER_START_S))
  until [ -s "$1" ]; do
    [ $SECONDS -lt $deadline ] || { echo "cluster: no $1 after ${CLUSTER_START_S} s" >&2; return 1; }
    sleep "$CLUSTER_POLL_S"
  done
  cluster_pids+=("$(cat "$1")")
}

cluster_stop() {  # SIGTERM each daemon by PID (slurmd, slurmctld, munged), SIGKILL after CLUSTER_STOP_S
  local i pid deadline
  for ((i = ${#cluster_pids[@]} - 1; i >= 0; i--)); do
    pid=${cluster_pids[$i]}
    kill -TERM "$pid" 2>/dev/null || continue
    deadline=$((SECONDS + CLUSTER_STOP_S))
    while kill -0 "$pid" 2>/dev/null && [ $SECONDS -lt $deadline ]; do sleep "$CLUSTER_POLL_S"; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  cluster_pids=()
}
