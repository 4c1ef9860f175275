#!/usr/bin/env bash
# soilsweep as a Slurm job array, for sites that forbid long-lived services: every array task is a
# worker (`soilsweep worker --until-empty`). The task that takes the lock on the shared run directory
# also hosts the scheduler, and keeps a worker of its own until the sweep is done; when the host ends
# early (cancelled, time limit) another task takes over (same database, nothing recomputed). See
# docs/operations.md ("Slurm"); tests/deploy/slurm_test.sh runs this script on a real one-node Slurm.
#
#   sbatch --array=0-63 --cpus-per-task=16 deploy/slurm/soilsweep-array.sbatch sweeps/paper.textproto
#
# Exit status of a task: the host's says whether the sweep finished (0 done, 3 stopped with jobs
# left: submit again to resume); a worker task's is 0 once the queue is empty. A task that finds the
# sweep already complete (it started late) exits 0.
# Needs a shared filesystem with working flock(1) (Lustre, GPFS, NFSv4) for SOILSWEEP_DIR.
# Environment: as soilsweep-sweep.sbatch (SOILSWEEP_BIN, SOILSWEEP_DIR, SOILSWEEP_KEYS,
# SOILSWEEP_LOCAL_DIR, SOILSWEEP_HOST, SOILSWEEP_SCHEDULER_ARGS, SOILSWEEP_WORKER_ARGS). SOILSWEEP_KEYS=none works
# only when every task runs on one node.
#SBATCH --job-name=soilsweep-array
#SBATCH --array=0-15
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=8
#SBATCH --time=12:00:00
#SBATCH --output=soilsweep-%A_%a.out
#SBATCH --signal=B:TERM@120
set -euo pipefail

sweep=${1:?usage: sbatch soilsweep-array.sbatch SWEEP.textproto}
bin=${SOILSWEEP_BIN:-/usr/local/bin/soilsweep}
run_dir=${SOILSWEEP_DIR:-${SLURM_SUBMIT_DIR:-$PWD}/soilsweep-run}
keys=${SOILSWEEP_KEYS:-$run_dir/keys}
task="${SLURM_ARRAY_JOB_ID:-$SLURM_JOB_ID}_${SLURM_ARRAY_TASK_ID:-0}"
local_dir=${SOILSWEEP_LOCAL_DIR:-${TMPDIR:-/tmp}/soilsweep-$task}
threads=${SLURM_CPUS_PER_TASK:-1}
read -r -a sched_args <<<"${SOILSWEEP_SCHEDULER_ARGS:-}"
read -r -a worker_args <<<"${SOILSWEEP_WORKER_ARGS:-}"

# Every wait of this script, in seconds:
# - the scheduler opens (and migrates) the database and binds in well under a second; a loaded node
#   or a slow filesystem is given a minute before the task fails
SCHED_START_S=${SOILSWEEP_SCHED_START_S:-60}
# - between two looks for a scheduler (scheduler.host) or the lock, and two tries of a starting one
RETRY_S=${SOILSWEEP_RETRY_S:-2}
# - a task that finds neither a scheduler nor the lock free this long fails: longer than a host's
#   start and its shutdown (stop-wait, then the backup of the database)
FIND_S=${SOILSWEEP_FIND_S:-600}
# - one health/status round trip: the scheduler answers in milliseconds; seconds on a loaded node
ROUND_TRIP_S=${SOILSWEEP_ROUND_TRIP_S:-5}
# - how often the host looks at the sweep while other tasks' workers run its last jobs
POLL_S=${SOILSWEEP_POLL_S:-2}
# - the host copies the database to SOILSWEEP_DIR this often: a lost host loses at most this much work
BACKUP_EVERY_S=${SOILSWEEP_BACKUP_EVERY_S:-600}
# - a worker that hears nothing from the scheduler this long exits (75) and the task looks up the
#   scheduler again (it moved to another task) or hosts it; longer than any pause of a live scheduler
GIVE_UP_S=${SOILSWEEP_GIVE_UP_S:-120}

say() { echo "soilsweep-array[$task]: $*"; }
die() { echo "soilsweep-array[$task]: $2" >&2; exit "$1"; }

addr_file=$run_dir/scheduler.host
shared_db=$run_dir/soils.db
db=$local_dir/soils.db
mkdir -p "$run_dir/logs"

sched_curve=()
worker_curve=()
client_curve=()
if [ "$keys" != none ]; then
  for f in scheduler.key_secret scheduler.key worker.key_secret client.key_secret allow; do
    [ -e "$keys/$f" ] || die 2 "$keys/$f missing; run deploy/slurm/make-keys.sh $keys"
  done
  sched_curve=(--curve-secret "$keys/scheduler.key_secret" --curve-allow "$keys/allow")
  worker_curve=(--curve-secret "$keys/worker.key_secret" --curve-server-key "$keys/scheduler.key")
  client_curve=(--curve-secret "$keys/client.key_secret" --curve-server-key "$keys/scheduler.key")
fi

is_host=
submitted=
sched_pid=
worker_pid=
nap_pid=
client_ep=
worker_ep=
nap() {  # nap SECONDS: sleep with the traps live (a foreground sleep would defer them)
  sleep "$1" &
  nap_pid=$!
  wait "$nap_pid" || true
  nap_pid=
}
backup() {  # the live database to shared storage (a consistent online copy, renamed when complete)
  "$bin" backup --db "$db" --out "$shared_db" >>"$run_dir/logs/backup-$task.log" 2>&1
}
healthy() { "$bin" health --scheduler "$client_ep" --timeout "$ROUND_TRIP_S" --quiet "${client_curve[@]}" 2>/dev/null; }
read_endpoints() {  # read_endpoints FILE: worker_ep, client_ep from a scheduler's endpoints file
  [ -s "$1" ] || return 1
  worker_ep=$(awk '$1 == "worker" {print $2}' "$1")
  client_ep=$(awk '$1 == "client" {print $2}' "$1")
  [ -n "$worker_ep" ] && [ -n "$client_ep" ]
}
sweep_json() { "$bin" status "$sweep" --json --scheduler "$client_ep" --timeout "$ROUND_TRIP_S" "${client_curve[@]}"; }

run_worker() {  # one worker until the queue is empty; returns its exit status (75: scheduler lost)
  "$bin" worker --connect "$worker_ep" --threads "$threads" --until-empty --give-up-after "$GIVE_UP_S" \
    --spool "${TMPDIR:-/tmp}/soilsweep-spool-$task" --id "$(hostname -s)-$task" "${worker_curve[@]}" \
    "${worker_args[@]}" >>"$run_dir/logs/worker-$task.log" 2>&1 9>&- &
  worker_pid=$!
  local rc=0
  wait "$worker_pid" || rc=$?
  worker_pid=
  return "$rc"
}

finish() {  # EXIT: the worker hands back, the host stops its scheduler and backs up
  local rc=$? sched_rc=
  set +e
  trap '' TERM INT
  [ -n "$nap_pid" ] && kill "$nap_pid" 2>/dev/null
  if [ -n "$worker_pid" ]; then
    kill -TERM "$worker_pid" 2>/dev/null
    wait "$worker_pid"
  fi
  if [ -n "$sched_pid" ]; then
    [ "$(cat "$addr_file" 2>/dev/null)" = "$(cat "$local_dir/endpoints" 2>/dev/null)" ] && rm -f "$addr_file"
    kill -TERM "$sched_pid"
    wait "$sched_pid"
    sched_rc=$?
    if [ ! -e "$db" ] || backup; then
      rm -rf "$local_dir"
    else
      echo "soilsweep-array[$task]: backup to $shared_db failed; the database stays in $local_dir on $(hostname)" >&2
      [ "$sched_rc" -ne 0 ] || sched_rc=1
    fi
  fi
  # A script error wins; a host stopped (signal) before the sweep was submitted = unfinished; a host
  # otherwise has its scheduler's word (0 finished, 3 not); a worker task its own status.
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 143 ]; then
    sched_rc=$rc
  elif [ -n "$is_host" ] && [ -z "$submitted" ]; then
    sched_rc=3
  elif [ -z "$sched_rc" ]; then
    sched_rc=$rc
  fi
  case $sched_rc in
    0) say "done${is_host:+: the sweep finished; results in $shared_db}" ;;
    3) say "stopped with the sweep unfinished: submit the array again to resume" ;;
    *) say "exit $sched_rc; see $run_dir/logs" ;;
  esac
  exit "$sched_rc"
}
trap finish EXIT
trap 'exit 143' TERM INT

host() {  # this task holds the lock: run the scheduler, submit, work until the sweep is done
  is_host=1
  mkdir -p "$local_dir"
  rm -f "$db" "$db-wal" "$db-shm" "$local_dir/endpoints"
  # The live database is node-local (SQLite's WAL needs a local filesystem); it starts from the copy
  # in SOILSWEEP_DIR (a self-contained backup file) and goes back there.
  [ -s "$shared_db" ] && cp "$shared_db" "$db"
  "$bin" scheduler --db "$db" --bind "tcp://*:*" --client-bind "tcp://*:*" --endpoints-file "$local_dir/endpoints" \
    --advertise-host "${SOILSWEEP_HOST:-$(hostname)}" \
    "${sched_curve[@]}" "${sched_args[@]}" >"$run_dir/logs/scheduler-$task.log" 2>&1 &
  sched_pid=$!
  local deadline=$((SECONDS + SCHED_START_S))
  until read_endpoints "$local_dir/endpoints" && healthy; do
    kill -0 "$sched_pid" 2>/dev/null || die 1 "the scheduler exited; see $run_dir/logs/scheduler-$task.log"
    [ $SECONDS -lt $deadline ] || die 1 "the scheduler did not answer within ${SCHED_START_S} s; see $run_dir/logs"
    nap "$RETRY_S"
  done
  # Idempotent: a re-submission reuses stored results and queues only what is missing. Published
  # after it, so that no task's worker sees an empty queue before the sweep is in.
  "$bin" submit "$sweep" --scheduler "$client_ep" "${client_curve[@]}"
  submitted=1
  cp "$local_dir/endpoints" "$addr_file.tmp" && mv "$addr_file.tmp" "$addr_file"
  say "hosting the scheduler on $(hostname): workers $worker_ep, clients $client_ep (also in $addr_file)"
  local next_backup=$((SECONDS + BACKUP_EVERY_S)) state
  while :; do
    state=$(sweep_json) || die 1 "the scheduler stopped answering; see $run_dir/logs/scheduler-$task.log"
    # (status --json is one JSON object on one line; matched without assuming its spacing, and with
    # grep rather than a JSON parser so that compute nodes need nothing beyond bash and coreutils)
    grep -Eq '"state" *: *"active"' <<<"$state" || break
    if grep -Eq '"queued" *: *[1-9]' <<<"$state"; then
      run_worker || say "worker exited $?; see $run_dir/logs/worker-$task.log"
    else
      nap "$POLL_S"  # the last jobs run on other tasks' workers; a lost one's job comes back queued
    fi
    if [ $SECONDS -ge $next_backup ]; then
      backup || echo "soilsweep-array[$task]: periodic backup to $shared_db failed" >&2
      next_backup=$((SECONDS + BACKUP_EVERY_S))
    fi
  done
  exit 0  # finish() stops the scheduler; its exit status becomes the task's
}

# Worker of a running scheduler, or its host; a task that finds neither looks again until FIND_S.
exec 9>>"$run_dir/scheduler.lock"
deadline=$((SECONDS + FIND_S))
while :; do
  if read_endpoints "$addr_file" && healthy; then
    rc=0
    run_worker || rc=$?
    case $rc in
      0) exit 0 ;;  # the queue is empty and this worker holds nothing
      75) say "the scheduler at $worker_ep is gone; looking again"; deadline=$((SECONDS + FIND_S)) ;;
      *) die "$rc" "the worker exited $rc; see $run_dir/logs/worker-$task.log" ;;
    esac
  elif flock -n 9; then
    host
  fi
  [ $SECONDS -lt $deadline ] || die 1 "no scheduler in $addr_file and the lock held by another task for ${FIND_S} s"
  nap "$RETRY_S"
done
