#!/usr/bin/env bash
# soilsweep as a Slurm job array, for sites that forbid long-lived services: every array task is a
# worker that drains the queue (`soilsweep worker --until-empty`) and then exits. The scheduler is
# hosted by whichever task first takes the lock on the shared run directory; it stays up only while
# there is work, and a later task takes over (same database, nothing recomputed) if that task ends.
# See docs/operations.md ("Slurm").
#
#   sbatch --array=0-63 --cpus-per-task=16 deploy/slurm/soilsweep-array.sbatch sweeps/paper.textproto
#
# Needs a shared filesystem with working flock(1) (Lustre, GPFS, NFSv4) for SOILSWEEP_DIR.
# Environment: as soilsweep-sweep.sbatch (SOILSWEEP_BIN, SOILSWEEP_DIR, SOILSWEEP_KEYS, SOILSWEEP_PORT).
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
port=${SOILSWEEP_PORT:-5555}
client_port=$((port + 1))
threads=${SLURM_CPUS_PER_TASK:-1}
task="${SLURM_ARRAY_JOB_ID:-$SLURM_JOB_ID}_${SLURM_ARRAY_TASK_ID:-0}"
addr_file=$run_dir/scheduler.host
mkdir -p "$run_dir/logs"

worker_curve=()
client_curve=()
sched_curve=()
if [ "$keys" != none ]; then
  sched_curve=(--curve-secret "$keys/scheduler.key_secret" --curve-allow "$keys/allow")
  worker_curve=(--curve-secret "$keys/worker.key_secret" --curve-server-key "$keys/scheduler.key")
  client_curve=(--curve-secret "$keys/client.key_secret" --curve-server-key "$keys/scheduler.key")
fi

healthy() {  # healthy HOST: the scheduler on HOST answers
  "$bin" health --scheduler "tcp://$1:$client_port" --timeout 3 --quiet "${client_curve[@]}" 2>/dev/null
}

sched_pid=
worker_pid=
cleanup() {
  [ -n "$worker_pid" ] && kill -TERM "$worker_pid" 2>/dev/null || true
  if [ -n "$sched_pid" ]; then
    kill -TERM "$sched_pid" 2>/dev/null || true
    wait "$sched_pid" 2>/dev/null || true
    rm -f "$addr_file"
  fi
}
trap 'cleanup; exit 143' TERM INT

host=$(hostname)
exec 9>>"$run_dir/scheduler.lock"
if ! { [ -s "$addr_file" ] && healthy "$(cat "$addr_file")"; } && flock -n 9; then
  # This task hosts the scheduler (the lock is held until this script exits).
  "$bin" scheduler --db "$run_dir/soils.db" --bind "tcp://*:$port" --client-bind "tcp://*:$client_port" \
    "${sched_curve[@]}" >"$run_dir/logs/scheduler-$task.log" 2>&1 &
  sched_pid=$!
  for _ in $(seq 60); do healthy "$host" && break; sleep 1; done
  healthy "$host" || { echo "soilsweep-array: scheduler did not start; see $run_dir/logs" >&2; cleanup; exit 1; }
  # Idempotent: a re-submission reuses stored results and queues only what is missing.
  "$bin" submit "$sweep" --scheduler "tcp://$host:$client_port" "${client_curve[@]}"
  echo "$host" >"$addr_file.tmp" && mv "$addr_file.tmp" "$addr_file"
else
  # Another task hosts it: wait for its address (it may be starting right now).
  for _ in $(seq 120); do
    [ -s "$addr_file" ] && healthy "$(cat "$addr_file")" && break
    sleep 5
  done
fi
[ -s "$addr_file" ] || { echo "soilsweep-array: no scheduler found in $addr_file" >&2; exit 1; }
sched_host=$(cat "$addr_file")

"$bin" worker --connect "tcp://$sched_host:$port" --threads "$threads" --until-empty \
  --spool "${TMPDIR:-/tmp}/soilsweep-spool-$task" --id "$host-$task" "${worker_curve[@]}" \
  >"$run_dir/logs/worker-$task.log" 2>&1 &
worker_pid=$!
wait "$worker_pid" || echo "soilsweep-array: worker exited non-zero; see $run_dir/logs/worker-$task.log" >&2
worker_pid=

if [ -n "$sched_pid" ]; then
  # Keep the scheduler until the other tasks have returned every job they hold.
  "$bin" status --watch --scheduler "tcp://$host:$client_port" "${client_curve[@]}" >/dev/null || true
  cleanup
  "$bin" backup --db "$run_dir/soils.db" --out "$run_dir/soils.backup.db"
fi
