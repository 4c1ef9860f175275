#!/usr/bin/env bash
# soilsweep on a Slurm allocation: the scheduler on the first node, one worker per node (srun), the
# sweep submitted, results in the database when every job is done. See docs/operations.md ("Slurm").
#
#   sbatch --nodes=4 --cpus-per-task=32 deploy/slurm/soilsweep-sweep.sbatch sweeps/paper.textproto
#
# Each worker runs jobs with --threads = --cpus-per-task. For several workers per node, use
# --ntasks-per-node=K with --cpus-per-task=cores/K. Environment (defaults in brackets):
#   SOILSWEEP_BIN   the binary [/usr/local/bin/soilsweep]
#   SOILSWEEP_DIR   shared run directory: database, logs [$SLURM_SUBMIT_DIR/soilsweep-run]
#   SOILSWEEP_KEYS  shared key directory (made by deploy/slurm/make-keys.sh) [$SOILSWEEP_DIR/keys];
#                   SOILSWEEP_KEYS=none runs without CURVE (then the scheduler binds loopback only,
#                   which only works on a single node)
#   SOILSWEEP_PORT  worker port; the client port is PORT+1 [5555]
#SBATCH --job-name=soilsweep
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=8
#SBATCH --time=24:00:00
#SBATCH --output=soilsweep-%j.out
#SBATCH --signal=B:TERM@120
set -euo pipefail

sweep=${1:?usage: sbatch soilsweep-sweep.sbatch SWEEP.textproto}
bin=${SOILSWEEP_BIN:-/usr/local/bin/soilsweep}
run_dir=${SOILSWEEP_DIR:-${SLURM_SUBMIT_DIR:-$PWD}/soilsweep-run}
keys=${SOILSWEEP_KEYS:-$run_dir/keys}
port=${SOILSWEEP_PORT:-5555}
client_port=$((port + 1))
threads=${SLURM_CPUS_PER_TASK:-1}
mkdir -p "$run_dir/logs"

# This script runs on the first node of the allocation: the scheduler runs here.
head_node=$(scontrol show hostnames "$SLURM_JOB_NODELIST" | head -n 1)
worker_ep="tcp://$head_node:$port"
client_ep="tcp://$head_node:$client_port"

sched_curve=()
worker_curve=()
client_curve=()
if [ "$keys" != none ]; then
  for f in scheduler.key_secret scheduler.key worker.key_secret client.key_secret allow; do
    [ -e "$keys/$f" ] || { echo "soilsweep-sweep: $keys/$f missing; run deploy/slurm/make-keys.sh $keys" >&2; exit 2; }
  done
  sched_curve=(--curve-secret "$keys/scheduler.key_secret" --curve-allow "$keys/allow")
  worker_curve=(--curve-secret "$keys/worker.key_secret" --curve-server-key "$keys/scheduler.key")
  client_curve=(--curve-secret "$keys/client.key_secret" --curve-server-key "$keys/scheduler.key")
fi

"$bin" scheduler --db "$run_dir/soils.db" --bind "tcp://*:$port" --client-bind "tcp://*:$client_port" \
  "${sched_curve[@]}" >"$run_dir/logs/scheduler-$SLURM_JOB_ID.log" 2>&1 &
sched_pid=$!

stop_all() {
  # SIGTERM: the workers hand their jobs back at once, the scheduler stops leasing and leaves the
  # database consistent; a later run of this script resumes where this one stopped.
  [ -n "${workers_pid:-}" ] && kill -TERM "$workers_pid" 2>/dev/null || true
  kill -TERM "$sched_pid" 2>/dev/null || true
  wait "$sched_pid" 2>/dev/null || true
}
trap 'stop_all; exit 143' TERM INT

# Wait until the scheduler answers (a real round trip on its client socket).
for _ in $(seq 60); do
  "$bin" health --scheduler "$client_ep" --timeout 2 --quiet "${client_curve[@]}" && break
  kill -0 "$sched_pid" 2>/dev/null || { echo "soilsweep-sweep: scheduler exited; see $run_dir/logs" >&2; exit 1; }
  sleep 1
done

# Submitting again after an interrupted run is safe: stored results are reused, not recomputed.
"$bin" submit "$sweep" --scheduler "$client_ep" "${client_curve[@]}"

# One worker per task; each leaves when the queue is empty and it holds nothing.
srun --ntasks="${SLURM_NTASKS:-$SLURM_NNODES}" --cpus-per-task="$threads" --kill-on-bad-exit=0 \
  --output="$run_dir/logs/worker-$SLURM_JOB_ID-%t.log" \
  "$bin" worker --connect "$worker_ep" --threads "$threads" --until-empty \
  --spool "${TMPDIR:-/tmp}/soilsweep-spool-$SLURM_JOB_ID" "${worker_curve[@]}" &
workers_pid=$!
wait "$workers_pid" || echo "soilsweep-sweep: some workers exited non-zero; see $run_dir/logs" >&2
workers_pid=

"$bin" status --scheduler "$client_ep" "${client_curve[@]}" || true
kill -TERM "$sched_pid"
wait "$sched_pid" || true
"$bin" backup --db "$run_dir/soils.db" --out "$run_dir/soils-$SLURM_JOB_ID.backup.db"
echo "soilsweep-sweep: results in $run_dir/soils.db (query: $bin query --db $run_dir/soils.db)"
