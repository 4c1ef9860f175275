#!/usr/bin/env bash
# soilsweep on a Slurm allocation: the scheduler on the first node, one worker per task (srun), the
# sweep submitted, results in the database when every job is done. See docs/operations.md ("Slurm");
# tests/deploy/slurm_test.sh runs this script on a real one-node Slurm.
#
#   sbatch --nodes=4 --ntasks-per-node=1 --cpus-per-task=32 deploy/slurm/soilsweep-sweep.sbatch sweeps/paper.textproto
#
# Each worker runs jobs with --threads = --cpus-per-task. The job's exit status says whether the sweep
# finished: 0 = every job of the sweep is done (or failed for good), 3 = it stopped with jobs left
# (drained, time limit: submit the same line again to resume), anything else = it could not run.
# Environment (defaults in brackets):
#   SOILSWEEP_BIN        the binary [/usr/local/bin/soilsweep]
#   SOILSWEEP_DIR        shared run directory: the database copy, logs, scheduler.host
#                        [$SLURM_SUBMIT_DIR/soilsweep-run]
#   SOILSWEEP_KEYS       shared key directory (deploy/slurm/make-keys.sh DIR) [$SOILSWEEP_DIR/keys];
#                        none = no CURVE: the scheduler binds loopback only, so one node only
#   SOILSWEEP_LOCAL_DIR  node-local directory of the live database [$TMPDIR/soilsweep-$SLURM_JOB_ID]
#   SOILSWEEP_HOST       the name (or address) workers and clients reach this node by [$(hostname)]
#   SOILSWEEP_SCHEDULER_ARGS, SOILSWEEP_WORKER_ARGS   extra options (e.g. "--lease-grace 30", "--drain")
# The scheduler's ports are chosen by the system (no clash with another job on the node); they are in
# SOILSWEEP_DIR/scheduler.host and in the job's output while it runs.
#SBATCH --job-name=soilsweep
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=8
#SBATCH --time=24:00:00
#SBATCH --output=soilsweep-%j.out
#SBATCH --signal=B:TERM@120
set -euo pipefail

sweep=${1:?usage: sbatch soilsweep-sweep.sbatch SWEEP.textproto}
bin=${SOILSWEEP_BIN:-/usr/local/bin/soilsweep}
run_dir=${SOILSWEEP_DIR:-${SLURM_SUBMIT_DIR:-$PWD}/soilsweep-run}
keys=${SOILSWEEP_KEYS:-$run_dir/keys}
local_dir=${SOILSWEEP_LOCAL_DIR:-${TMPDIR:-/tmp}/soilsweep-$SLURM_JOB_ID}
threads=${SLURM_CPUS_PER_TASK:-1}
read -r -a sched_args <<<"${SOILSWEEP_SCHEDULER_ARGS:-}"
read -r -a worker_args <<<"${SOILSWEEP_WORKER_ARGS:-}"

# Every wait of this script, in seconds:
# - the scheduler opens (and migrates) the database and binds in well under a second; a loaded head
#   node or a slow filesystem is given a minute before the job fails
SCHED_START_S=${SOILSWEEP_SCHED_START_S:-60}
# - between two tries of a scheduler that is starting
RETRY_S=${SOILSWEEP_RETRY_S:-1}
# - one health/status round trip: the scheduler answers in milliseconds; seconds on a loaded node
ROUND_TRIP_S=${SOILSWEEP_ROUND_TRIP_S:-5}
# - how often the script looks at its workers and the clock (traps run at once regardless)
POLL_S=${SOILSWEEP_POLL_S:-2}
# - the database is copied to SOILSWEEP_DIR this often: a lost node loses at most this much work
BACKUP_EVERY_S=${SOILSWEEP_BACKUP_EVERY_S:-600}
# - a worker that hears nothing from the scheduler this long exits (75) instead of reconnecting
#   forever; longer than any pause of a live scheduler (a backup, a large submit)
GIVE_UP_S=${SOILSWEEP_GIVE_UP_S:-300}

say() { echo "soilsweep-sweep: $*"; }
die() { echo "soilsweep-sweep: $2" >&2; exit "$1"; }

addr_file=$run_dir/scheduler.host
shared_db=$run_dir/soils.db
db=$local_dir/soils.db
mkdir -p "$run_dir/logs" "$local_dir"

sched_curve=()
worker_curve=()
client_curve=()
if [ "$keys" = none ]; then
  [ "${SLURM_JOB_NUM_NODES:-1}" -eq 1 ] || die 2 "SOILSWEEP_KEYS=none binds loopback only; use one node or make keys"
else
  for f in scheduler.key_secret scheduler.key worker.key_secret client.key_secret allow; do
    [ -e "$keys/$f" ] || die 2 "$keys/$f missing; run deploy/slurm/make-keys.sh $keys"
  done
  sched_curve=(--curve-secret "$keys/scheduler.key_secret" --curve-allow "$keys/allow")
  worker_curve=(--curve-secret "$keys/worker.key_secret" --curve-server-key "$keys/scheduler.key")
  client_curve=(--curve-secret "$keys/client.key_secret" --curve-server-key "$keys/scheduler.key")
fi

# One scheduler per run directory: the lock is held until this script and its scheduler exit.
exec 9>>"$run_dir/scheduler.lock"
flock -n 9 || die 1 "another job holds $run_dir/scheduler.lock (one scheduler per run directory)"

sched_pid=
workers_pid=
nap_pid=
client_ep=
submitted=
nap() {  # nap SECONDS: sleep with the traps live (a foreground sleep would defer them)
  sleep "$1" &
  nap_pid=$!
  wait "$nap_pid" || true
  nap_pid=
}
backup() {  # the live database to shared storage (a consistent online copy, renamed when complete)
  "$bin" backup --db "$db" --out "$shared_db" >>"$run_dir/logs/backup-$SLURM_JOB_ID.log" 2>&1
}
healthy() { "$bin" health --scheduler "$client_ep" --timeout "$ROUND_TRIP_S" --quiet "${client_curve[@]}" 2>/dev/null; }

finish() {  # EXIT: drain the workers, stop the scheduler, back up; the exit status says if the sweep finished
  local rc=$? sched_rc=
  set +e
  trap '' TERM INT
  [ -n "$nap_pid" ] && kill "$nap_pid" 2>/dev/null
  if [ -n "$workers_pid" ] && kill -0 "$workers_pid" 2>/dev/null; then
    # SIGTERM to the tasks of the job's steps, not to srun (srun would SIGKILL them): each worker hands
    # its job back at once and exits; srun returns when they all have.
    say "draining: SIGTERM to the workers of job $SLURM_JOB_ID, waiting for their hand-back"
    scancel --signal=TERM "$SLURM_JOB_ID" || kill -TERM "$workers_pid"
    wait "$workers_pid"
  fi
  if [ -n "$sched_pid" ]; then
    [ "$(cat "$addr_file" 2>/dev/null)" = "$(cat "$local_dir/endpoints" 2>/dev/null)" ] && rm -f "$addr_file"
    [ -n "$client_ep" ] && "$bin" status --scheduler "$client_ep" --timeout "$ROUND_TRIP_S" "${client_curve[@]}"
    kill -TERM "$sched_pid"
    wait "$sched_pid"
    sched_rc=$?
    if [ ! -e "$db" ] || backup; then
      rm -rf "$local_dir"
      [ -e "$shared_db" ] && say "results in $shared_db (query: $bin query --db $shared_db)"
    else
      echo "soilsweep-sweep: backup to $shared_db failed; the database stays in $local_dir on $(hostname)" >&2
      [ "$sched_rc" -ne 0 ] || sched_rc=1
    fi
  fi
  # A script error wins; stopped (signal) before the sweep was submitted = unfinished; otherwise the
  # scheduler's word (0 finished, 3 not).
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 143 ]; then
    sched_rc=$rc
  elif [ -z "$submitted" ]; then
    sched_rc=3
  fi
  case $sched_rc in
    0) say "the sweep finished" ;;
    3) say "stopped with the sweep unfinished: submit again to resume" ;;
    *) say "failed (exit $sched_rc); see $run_dir/logs" ;;
  esac
  exit "$sched_rc"
}
trap finish EXIT
trap 'exit 143' TERM INT

# The live database is node-local (SQLite's WAL needs a local filesystem); it starts from the copy
# in SOILSWEEP_DIR, which is a self-contained backup file, and goes back there at the end.
rm -f "$db" "$db-wal" "$db-shm"
[ -s "$shared_db" ] && cp "$shared_db" "$db"

# The ports are the system's choice (tcp://*:*); the scheduler writes the ones it got.
"$bin" scheduler --db "$db" --bind "tcp://*:*" --client-bind "tcp://*:*" --endpoints-file "$local_dir/endpoints" \
  --advertise-host "${SOILSWEEP_HOST:-$(hostname)}" \
  "${sched_curve[@]}" "${sched_args[@]}" >"$run_dir/logs/scheduler-$SLURM_JOB_ID.log" 2>&1 &
sched_pid=$!
deadline=$((SECONDS + SCHED_START_S))
until [ -n "$client_ep" ] && healthy; do
  kill -0 "$sched_pid" 2>/dev/null || die 1 "the scheduler exited; see $run_dir/logs/scheduler-$SLURM_JOB_ID.log"
  [ $SECONDS -lt $deadline ] || die 1 "the scheduler did not answer within ${SCHED_START_S} s; see $run_dir/logs"
  nap "$RETRY_S"
  [ -s "$local_dir/endpoints" ] && client_ep=$(awk '$1 == "client" {print $2}' "$local_dir/endpoints")
done
worker_ep=$(awk '$1 == "worker" {print $2}' "$local_dir/endpoints")
cp "$local_dir/endpoints" "$addr_file.tmp" && mv "$addr_file.tmp" "$addr_file"
say "scheduler on $(hostname): workers $worker_ep, clients $client_ep (also in $addr_file)"

# Submitting again after an interrupted run is safe: stored results are reused, not recomputed.
"$bin" submit "$sweep" --scheduler "$client_ep" "${client_curve[@]}"
submitted=1

# One worker per task, each with its own spool; each leaves when nothing is queued and it holds
# nothing (a lease of a lost worker counts as queued until it returns to the queue).
srun --ntasks="${SLURM_NTASKS:-$SLURM_NNODES}" --cpus-per-task="$threads" --kill-on-bad-exit=0 \
  --output="$run_dir/logs/worker-$SLURM_JOB_ID-%t.log" \
  bash -c 'exec "$0" worker --connect "$1" --threads "$2" --until-empty --give-up-after "$3" \
    --spool "${TMPDIR:-/tmp}/soilsweep-spool-$SLURM_JOB_ID-$SLURM_PROCID" \
    --id "$(hostname -s)-$SLURM_JOB_ID-$SLURM_PROCID" "${@:4}"' \
  "$bin" "$worker_ep" "$threads" "$GIVE_UP_S" "${worker_curve[@]}" "${worker_args[@]}" 9>&- &
workers_pid=$!

next_backup=$((SECONDS + BACKUP_EVERY_S))
while kill -0 "$workers_pid" 2>/dev/null; do
  nap "$POLL_S"
  if [ $SECONDS -ge $next_backup ]; then
    backup || echo "soilsweep-sweep: periodic backup to $shared_db failed" >&2
    next_backup=$((SECONDS + BACKUP_EVERY_S))
  fi
done
workers_rc=0
wait "$workers_pid" || workers_rc=$?
workers_pid=
[ "$workers_rc" -eq 0 ] || say "some workers exited non-zero ($workers_rc); see $run_dir/logs/worker-$SLURM_JOB_ID-*.log"
exit 0  # finish() stops the scheduler; its exit status becomes the job's
