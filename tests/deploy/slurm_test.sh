#!/usr/bin/env bash
# The two deploy/slurm forms on a real Slurm (Debian 12's slurm-wlm 22.05 + munge): a one-node
# cluster started by PID in a private directory (slurm_cluster.sh), the tiny sweep
# (sweeps/tiny.textproto, 8 jobs), and what a cluster does to a job:
#   A  one allocation, CURVE keys at the documented default path, tiny-slow.textproto (tiny's 8 jobs at a
#      smaller step, so that a lease outlasts the status that shows it): scancel --signal=TERM of the whole
#      job mid-sweep (FAILED, exit 3: unfinished), resubmitted; there kill -9 of a worker once nothing
#      is queued: the other worker stays for its job (COMPLETED, 8 results)
#   B  one allocation, SOILSWEEP_KEYS=none: the time limit's warning signal mid-job (the job's exit
#      says unfinished, or TIMEOUT), resubmitted (COMPLETED, 8 results)
#   C  job array of 4 tasks on the 16-job tiny-16.textproto: scancel of one worker task (CANCELLED), the host task cancelled while
#      workers run (CANCELLED, exit 3): another task takes over the scheduler; kill -9 of the last
#      worker task's worker process (that task FAILED 137): the new host runs its job once the
#      lease expires and finishes the sweep (COMPLETED, 16 results)
#   D  a late array task while the run directory's lock is held: it retries, finds the sweep
#      complete and exits 0 without recomputing anything
#   E  missing keys: the job fails at once (exit 2) naming the missing file; a job whose submit fails
#      after the scheduler started (exit 2, submit's) leaves no scheduler behind
# After every job: no soilsweep process and no scheduler port left behind; at the end the daemons
# are stopped by PID. A, B and C run side by side.
# Usage: slurm_test.sh SOILSWEEP_BIN SOURCE_DIR   (root: it installs slurm-wlm and munge if missing)
set -euo pipefail
bin=$(realpath "${1:?usage: slurm_test.sh SOILSWEEP_BIN SOURCE_DIR}")
src=$(realpath "${2:?usage: slurm_test.sh SOILSWEEP_BIN SOURCE_DIR}")
here=$(dirname "$(realpath "${BASH_SOURCE[0]}")")

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "slurm_test: SKIPPED: slurm-wlm/munge missing and not root (deploy/install-deps.sh --with-slurm)"
    exit 77
  fi
  "$src/deploy/install-deps.sh" --with-slurm
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "slurm_test: SKIPPED: starting slurmd needs root"
  exit 77
fi

# Waits of the test, in seconds (generous: the machine may be a loaded 2-core CI box):
JOB_END_S=${JOB_END_S:-240}  # a job reaches a final state (a tiny sweep is about a minute of DEM work)
EVENT_S=${EVENT_S:-180}      # a condition inside a running job (a first result, a lease held)
SETTLE_S=${SETTLE_S:-30}     # after a job ended, its processes are gone (Slurm reaps the steps)
LOCK_HOLD_S=${LOCK_HOLD_S:-6} # D: the test holds the run directory's lock this long
POLL_S=${POLL_S:-0.5}        # how often a condition is looked at
STATUS_S=${STATUS_S:-5}      # one status round trip to a running scheduler
A_LEASE_GRACE_S=${A_LEASE_GRACE_S:-25}  # A (d): longer than one tiny job (4-15 s here)
# Tuning given to the scripts (each a named wait of theirs): a lost worker's lease returns after 6 s
# instead of 60, a resumed scheduler keeps old leases 4 s, it waits 3 s for in-flight results on
# SIGTERM, a worker gives up on a silent scheduler after 8 s; the scripts look every second.
export SOILSWEEP_SCHEDULER_ARGS="--lease-grace 6 --resume-grace 4 --stop-wait 3"
export SOILSWEEP_GIVE_UP_S=8 SOILSWEEP_POLL_S=1 SOILSWEEP_RETRY_S=1
export SOILSWEEP_BIN=$bin SOILSWEEP_PRESETS=$src/presets

work=$(mktemp -d /tmp/soilsweep-slurm-test.XXXXXX)
export TMPDIR=$work/tmp
mkdir -p "$TMPDIR"
. "$here/slurm_cluster.sh"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
ok() { echo "ok: $*"; }
on_exit() {
  local rc=$?
  set +e
  scancel --quiet --full --signal=KILL --user=root 2>/dev/null  # jobs of this private cluster only
  local deadline=$((SECONDS + SETTLE_S))
  while [ -n "$(squeue -h 2>/dev/null)" ] && [ $SECONDS -lt $deadline ]; do sleep "$POLL_S"; done
  cluster_stop
  if [ "$rc" -ne 0 ] || [ "$failures" -ne 0 ]; then
    echo "slurm_test: logs in $work"
  else
    rm -rf "$work"
  fi
}
trap on_exit EXIT
trap 'exit 143' TERM INT
t_start=$SECONDS
cluster_start "$work/cluster" || { tail -n 30 "$work"/cluster/log/*.log; exit 1; }
echo "slurm_test: cluster up in $((SECONDS - t_start)) s (daemons ${cluster_pids[*]})"

# --- helpers ---------------------------------------------------------------------------------
field() { scontrol show job -o "$1" 2>/dev/null | tr ' ' '\n' | sed -n "s/^$2=//p" | head -n 1; }
state_of() { echo "$(field "$1" JobState) $(field "$1" ExitCode)"; }  # e.g. "COMPLETED 0:0"
final_state() {
  case $(field "$1" JobState) in COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | PREEMPTED) return 0 ;; esac
  return 1
}
wait_for() {  # wait_for SECONDS WHAT COMMAND...: true once COMMAND succeeds
  local limit=$1 what=$2 deadline=$((SECONDS + $1))
  shift 2
  until "$@"; do
    [ $SECONDS -lt $deadline ] || { echo "slurm_test: no '$what' within $limit s"; return 1; }
    sleep "$POLL_S"
  done
}
wait_end() {  # wait_end JOBID...: every job (array task) is in a final state
  local j
  for j in "$@"; do wait_for "$JOB_END_S" "job $j ended" final_state "$j" || return 1; done
}
client_keys() {  # client options for the run directory RUN (keys in RUN/keys, or none)
  [ -d "$1/keys" ] && echo "--curve-secret $1/keys/client.key_secret --curve-server-key $1/keys/scheduler.key"
}
sweep_of() { case $1 in "$work"/C*) echo tiny-16 ;; "$work"/A*) echo tiny-slow ;; *) echo tiny ;; esac; }  # sweep_of RUN: its sweep's name
jobs_of() { case $1 in "$work"/[BC]*) echo 16 ;; *) echo 8 ;; esac; }      # jobs_of RUN: its sweep's job count
sched_status() {  # sched_status RUN [--json]: the running scheduler's status (via scheduler.host)
  local ep
  ep=$(awk '$1 == "client" {print $2}' "$1/scheduler.host" 2>/dev/null) || return 1
  [ -n "$ep" ] || return 1
  # shellcheck disable=SC2046
  "$bin" status "$(sweep_of "$1")" --scheduler "$ep" --timeout "$STATUS_S" $(client_keys "$1") "${@:2}" 2>/dev/null
}
sweep_field() {  # sweep_field FIELD: FIELD of the first sweep of the status --json on stdin (parsed)
  python3 -c 'import json, sys; print(json.load(sys.stdin)["sweeps"][0][sys.argv[1]])' "$1" 2>/dev/null
}
done_at_least() { local n; n=$(sched_status "$1" --json | sweep_field done) && [ "$n" -ge "$2" ]; }
holds_lease() { sched_status "$1" | grep "^  $2: 1/1 busy" >/dev/null; }  # holds_lease RUN WORKER_ID
results() {  # "results distinct-jobs jobs done-jobs leased-jobs" in RUN's shared database copy
  sqlite3 "file:$1/soils.db?mode=ro" "SELECT (SELECT count(*) FROM results), (SELECT count(DISTINCT job_id) FROM results),
    (SELECT count(*) FROM jobs), (SELECT count(*) FROM jobs WHERE state = 'done'),
    (SELECT count(*) FROM jobs WHERE state = 'leased')" 2>/dev/null | tr '|' ' ' || true
}
unfinished_kept() {  # unfinished_kept "R D J DONE LEASED" MIN [JOBS]: MIN..JOBS-1 results, one per done job, none leased
  local n d j dn l jobs=${3:-8}
  read -r n d j dn l <<<"$1"
  [ "$n" -ge "$2" ] && [ "$n" -lt "$jobs" ] && [ "$d" = "$n" ] && [ "$dn" = "$n" ] && [ "$j" = "$jobs" ] && [ "$l" = 0 ]
}
expect_state() {  # expect_state JOBID WHAT PATTERN: the job's "STATE EXIT:SIG" matches PATTERN
  local s
  s=$(state_of "$1")
  if [[ $s =~ ^($3)$ ]]; then ok "$2: job $1 $s"; else fail "$2: job $1 ended '$s', expected '$3'"; fi
}
expect_results() {  # expect_results RUN WHAT: one result per job of RUN's sweep, every job done
  local r n
  r=$(results "$1") n=$(jobs_of "$1")
  if [ "$r" = "$n $n $n $n 0" ]; then ok "$2: $n results, one per job"; else fail "$2: results/distinct/jobs/done/leased = '$r'"; fi
}
ports_of() {  # the scheduler ports a run directory's jobs printed in their output
  grep -ho 'tcp://[^ ,]*:[0-9]*' "$1"/job-*.out 2>/dev/null | sed 's/.*://' | sort -u
}
listening() {  # listening PORT: something listens on TCP PORT (IPv4 or IPv6)
  ss -Htln "sport = :$1" | grep -q .
}
left_behind() {  # left_behind RUN JOBID...: processes of those jobs, listening scheduler ports of RUN
  local ids p
  ids=$(IFS='|'; echo "${*:2}")
  # every scheduler (--db) and worker (--spool) path of a job has soilsweep-[spool-]JOBID in it
  pgrep -af "soilsweep (scheduler|worker) .*$TMPDIR/soilsweep-(spool-)?($ids)[-_/]" || true
  for p in $(ports_of "$1"); do listening "$p" && echo "port $p still listening"; done
  return 0
}
no_left_behind() { [ -z "$(left_behind "$@")" ]; }
expect_clean() {  # expect_clean WHAT RUN JOBID...: nothing left behind once those jobs ended
  local left="" what=$1
  shift
  wait_for "$SETTLE_S" "$what: nothing left behind" no_left_behind "$@" || left=$(left_behind "$@")
  if [ -z "$left" ]; then ok "$what: no process or port left behind"; else fail "$what: left behind: $left"; fi
}
submit_sweep() {  # submit_sweep RUN_DIR SBATCH_ARGS...: job id of the one-allocation form (sweep: $SWEEP, default tiny)
  (cd "$1" && sbatch --parsable --output="$1/job-%j.out" "${@:2}" "$src/deploy/slurm/soilsweep-sweep.sbatch" \
    "${SWEEP:-$src/sweeps/tiny.textproto}")
}
submit_array() {  # submit_array RUN_DIR SWEEP_FILE SBATCH_ARGS...: job id of the array form
  (cd "$1" && sbatch --parsable --output="$1/job-%A_%a.out" "${@:3}" "$src/deploy/slurm/soilsweep-array.sbatch" "$2")
}
worker_pid() { pgrep -f "soilsweep worker .*--id $1( |$)" | head -n 1; }  # worker_pid WORKER_ID
# kill_leased RUN WORKER_ID: kill -9 the worker only if it still holds a lease once stopped. A status
# that shows it busy can be a few ms old, and a kill that lands just after its job ended finds no lease
# to lose (CI at fe481c8: the kill came 90 ms after the job's result was stored). SIGSTOP freezes the
# worker (its ZeroMQ thread too), so no result leaves it after the stop; a result sent just before it
# reaches the scheduler within the pause, and a second status then no longer shows the worker busy: it
# is let go (SIGCONT) and the caller waits for the next chance.
kill_leased() {
  local p
  p=$(worker_pid "$2") && [ -n "$p" ] || return 1
  kill -STOP "$p" 2>/dev/null || return 1
  sleep 0.3
  if holds_lease "$1" "$2"; then kill -9 "$p" && return 0; fi
  kill -CONT "$p" 2>/dev/null
  return 1
}
node=$(hostname -s)

# --- E: keys missing, in both forms: exit 2 at once, naming the file (point 1) -----------------
mkdir -p "$work/E"
e1=$(submit_sweep "$work/E" --ntasks=1 --cpus-per-task=1)
e2=$(submit_array "$work/E" "$src/sweeps/tiny.textproto" --array=0 --cpus-per-task=1)
wait_end "$e1" "${e2}_0"
expect_state "$e1" "E one allocation without keys" "FAILED 2:0"
expect_state "${e2}_0" "E array without keys" "FAILED 2:0"
grep -q "soilsweep-run/keys/scheduler.key_secret missing; run deploy/slurm/make-keys.sh" "$work/E/job-$e1.out" \
  && grep -q "keys/scheduler.key_secret missing" "$work/E/job-${e2}_0.out" \
  && ok "E: the missing key file is named" || fail "E: no 'missing' line: $(cat "$work"/E/job-*.out)"

# --- E: a job that fails after its scheduler started (the sweep file does not exist) stops it: no
# scheduler outlives the job, no port stays taken (point 8)
e3=$(cd "$work/E" && SOILSWEEP_KEYS=none SOILSWEEP_DIR=$work/E/nokeys sbatch --parsable --output="$work/E/job-%j.out" \
  --ntasks=1 --cpus-per-task=1 "$src/deploy/slurm/soilsweep-sweep.sbatch" "$work/E/no-such-sweep.textproto")
wait_end "$e3"
expect_state "$e3" "E submit failed after the scheduler started (submit's exit)" "FAILED 2:0"
grep -q "scheduler on $node" "$work/E/job-$e3.out" && ok "E: the scheduler had started" || fail "E: $(cat "$work/E/job-$e3.out")"
expect_clean "E" "$work/E" "$e1" "$e2" "$e3"

# --- A, B, C side by side -----------------------------------------------------------------------
mkdir -p "$work/A" "$work/B" "$work/C"
# A: keys made where the docs say (the scripts' default: $SLURM_SUBMIT_DIR/soilsweep-run/keys)
(cd "$work/A" && "$src/deploy/slurm/make-keys.sh" soilsweep-run/keys "$bin" >/dev/null)
a1=$(SWEEP=$here/tiny-slow.textproto submit_sweep "$work/A" --ntasks=2 --cpus-per-task=1)
# B: no keys, one worker, a one-minute limit whose warning (B:TERM when 59 s are left) comes at
# slurmctld's next time-limit check, within its 30 s period: mid-sweep (one worker needs longer: the
# 16 jobs of tiny-16, ~45 s of one core (its time step is 0.4 of tiny's); the 8 of tiny ended first)
b1=$(SWEEP=$here/tiny-16.textproto SOILSWEEP_KEYS=none SOILSWEEP_DIR=$work/B submit_sweep "$work/B" --ntasks=1 --cpus-per-task=1 --time=1 \
  --signal=B:TERM@59)
# C: an array of 4 one-CPU tasks with keys of its own
"$src/deploy/slurm/make-keys.sh" "$work/C/keys" "$bin" >/dev/null
c=$(SOILSWEEP_DIR=$work/C SOILSWEEP_KEYS=$work/C/keys submit_array "$work/C" "$here/tiny-16.textproto" --array=0-3 --cpus-per-task=1)
echo "slurm_test: A=$a1 B=$b1 C=$c submitted at $((SECONDS - t_start)) s"

# A (a): the whole job gets scancel --signal=TERM once a result is stored
ra=$work/A/soilsweep-run
if wait_for "$EVENT_S" "A: first result" done_at_least "$ra" 1; then
  scancel --signal=TERM "$a1"
fi
# C: which task hosts the scheduler (it wrote logs/scheduler-TASK.log), the others are workers
wait_for "$EVENT_S" "C: scheduler hosted" eval 'ls "$work/C/logs/" 2>/dev/null | grep -q "^scheduler-"' || true
c_host=$(ls "$work/C/logs/" | sed -n "s/^scheduler-${c}_\([0-9]*\)\.log$/\1/p" | head -n 1 || true)
c_workers=()
for k in 0 1 2 3; do [ "$k" = "$c_host" ] || c_workers+=("$k"); done
echo "slurm_test: C host task ${c}_$c_host, workers ${c_workers[*]/#/${c}_}"
# C (c): scancel of one worker task while it holds a lease; (e): the host task cancelled while
# another worker task runs a job
wc1=${c_workers[0]} wc2=${c_workers[1]} wc3=${c_workers[2]}
if wait_for "$EVENT_S" "C: task $wc1 holds a lease" holds_lease "$work/C" "$node-${c}_$wc1"; then
  scancel "${c}_$wc1"
fi
if wait_for "$EVENT_S" "C: task $wc2 holds a lease" holds_lease "$work/C" "$node-${c}_$wc2"; then
  scancel "${c}_$c_host"
fi
wait_end "$a1"
expect_state "$a1" "A (a) scancel --signal=TERM mid-sweep" "FAILED 3:0"
r=$(results "$ra")
# unfinished, the finished results kept, and no job left leased: every running job was handed back
unfinished_kept "$r" 1 && ok "A: '$r' (results distinct jobs done leased): handed back, kept" \
  || fail "A: after the drain (results distinct jobs done leased): '$r'"
expect_clean "A after the drain" "$ra" "$a1"
# The resubmission's lease grace is longer than the other worker's last job, so that this worker runs
# out of work while the killed one's lease is still pending (it must not leave then).
a2=$(SWEEP=$here/tiny-slow.textproto SOILSWEEP_SCHEDULER_ARGS="--lease-grace $A_LEASE_GRACE_S --resume-grace 4 --stop-wait 3" \
  submit_sweep "$work/A" --ntasks=2 --cpus-per-task=1)
# A (d) in the one-allocation form, watched in the background: once nothing is queued, kill -9 a
# worker that holds a lease; the other (--until-empty) has run out of work (or does once its own job
# ends) while the killed one's lease is pending, and must stay for that job and run it. Which worker
# holds the last leases depends on timing (the first run may leave one job or several), so the test
# kills whichever holds one, not a fixed one.
queue_empty_busy_worker() {  # prints a worker that holds a lease while nothing is queued
  # One status call for both facts (the window can be a few seconds with the batched force loop):
  # the sweep line says "N queued", a worker line "  ID: 1/1 busy".
  local st w
  st=$(sched_status "$ra") || return 1
  grep -q "^sweep .*, 0 queued," <<<"$st" || return 1
  for w in "$node-$a2-0" "$node-$a2-1"; do grep -q "^  $w: 1/1 busy" <<<"$st" && { echo "$w"; return 0; }; done
  return 1
}
(
  wait_for "$EVENT_S" "A: queue empty, a worker busy and killed holding its lease" \
    eval 'victim=$(queue_empty_busy_worker) && kill_leased "$ra" "$victim"' || exit 0
  echo "$victim" >"$work/A/killed"
) &
a_killer=$!
# C: task wc2 or wc3 takes over the scheduler (a second scheduler log); (d) kill -9 of the other's
# worker while it holds a lease: the new host's own worker must run that job once its lease expires
new_host() { ls "$work/C/logs/" | sed -n "s/^scheduler-${c}_\([0-9]*\)\.log$/\1/p" | grep -vx "$c_host" | head -n 1 || true; }
wait_for "$EVENT_S" "C: a task took over the scheduler" eval '[ -n "$(new_host)" ]' || true
c_host2=$(new_host)
c_lost=$wc2
[ "$c_host2" = "$wc2" ] && c_lost=$wc3
echo "slurm_test: C task ${c}_$c_host2 took over; killing the worker of ${c}_$c_lost"
wait_for "$EVENT_S" "C: task $c_lost killed holding a lease" kill_leased "$work/C" "$node-${c}_$c_lost" \
  && echo "slurm_test: killed the worker of ${c}_$c_lost (kill -9) while it held a lease"
wait_end "$b1"
expect_state "$b1" "B (b) time limit mid-job" "FAILED 3:0|TIMEOUT 0:[0-9]+"
r=$(results "$work/B")
unfinished_kept "$r" 0 16 && ok "B: '$r': handed back, kept" \
  || fail "B: after the time limit (results distinct jobs done leased): '$r'"
grep -q "scheduler on $node: workers tcp://127.0.0.1:" "$work/B/job-$b1.out" \
  && ok "B: without keys the workers connect to 127.0.0.1" || fail "B: $(grep 'scheduler on' "$work/B/job-$b1.out")"
expect_clean "B after the time limit" "$work/B" "$b1"
b2=$(SWEEP=$here/tiny-16.textproto SOILSWEEP_KEYS=none SOILSWEEP_DIR=$work/B submit_sweep "$work/B" --ntasks=2 --cpus-per-task=1)

wait_end "$a2" "$b2" "${c}_0" "${c}_1" "${c}_2" "${c}_3"
wait "$a_killer" || true
expect_state "$a2" "A resubmitted, a worker killed once the queue was empty" "COMPLETED 0:0"
killed=$(cat "$work/A/killed" 2>/dev/null || true)
[ -n "$killed" ] && grep -q "worker $killed lost (silent" "$ra/logs/scheduler-$a2.log" \
  && grep -q "lease expired: no heartbeat from worker $killed" "$ra/logs/scheduler-$a2.log" \
  && ok "A (d): $killed killed with nothing queued; its job re-queued and run by the other worker" \
  || fail "A (d): killed '$killed'; $(grep -h "lost\|expired" "$ra/logs/scheduler-$a2.log")"
grep -q "workers on tcp://0.0.0.0:" "$ra/logs/scheduler-$a2.log" \
  && ok "A: the scheduler logs the address it is bound to" || fail "A: $(grep -h 'workers on' "$ra/logs/scheduler-$a2.log")"
spools=$(grep -ho "spool [^ ]*" "$ra"/logs/worker-"$a2"-*.log | sort -u | wc -l)
[ "$spools" = 2 ] && ok "A: one spool per worker task" || fail "A: $spools distinct spools for 2 worker tasks"
expect_results "$ra" "A (a)"
expect_clean "A" "$ra" "$a1" "$a2"
expect_state "$b2" "B resubmitted" "COMPLETED 0:0"
expect_results "$work/B" "B (b)"
expect_clean "B" "$work/B" "$b1" "$b2"
expect_state "${c}_$wc1" "C (c) scancel of a worker task (its trap ran: 143)" "CANCELLED 143:0"
expect_state "${c}_$c_host" "C (e) host task cancelled (it said: unfinished)" "CANCELLED 3:0"
expect_state "${c}_$c_lost" "C (d) kill -9 of a worker" "FAILED 137:0"
expect_state "${c}_$c_host2" "C: the task that took over finished the sweep" "COMPLETED 0:0"
grep -q "stopped with the sweep unfinished" "$work/C/job-${c}_$c_host.out" \
  && ok "C: the cancelled host stopped its scheduler and backed up" || fail "C: host output: $(cat "$work/C/job-${c}_$c_host.out")"
grep -q "worker $node-${c}_$c_lost lost (silent" "$work/C/logs/scheduler-${c}_$c_host2.log" \
  && grep -q "stored (from $node-${c}_$c_host2)" "$work/C/logs/scheduler-${c}_$c_host2.log" \
  && ok "C: the new host saw the killed worker lost; its own worker ran jobs" \
  || fail "C: $node-${c}_$c_lost not lost in $work/C/logs/scheduler-${c}_$c_host2.log"
expect_results "$work/C" "C (c, d, e)"
expect_clean "C" "$work/C" "$c"

# --- D: a late task while the lock is held retries, then finds the sweep complete ---------------
flock "$work/C/scheduler.lock" sleep "$LOCK_HOLD_S" &
holder=$!
t_d=$SECONDS
d=$(SOILSWEEP_DIR=$work/C SOILSWEEP_KEYS=$work/C/keys submit_array "$work/C" "$here/tiny-16.textproto" --array=0 --cpus-per-task=1)
wait_end "${d}_0"
wait "$holder"
expect_state "${d}_0" "D late task, sweep complete" "COMPLETED 0:0"
[ $((SECONDS - t_d)) -ge "$LOCK_HOLD_S" ] && ok "D: waited for the lock" || fail "D: ended before the lock was free"
grep -q "16 jobs: 0 queued, 16 reused" "$work/C/job-${d}_0.out" && ! grep -q "stored (from" "$work/C/logs/scheduler-${d}_0.log" \
  && ok "D: nothing recomputed" || fail "D: $(cat "$work/C/job-${d}_0.out")"
expect_results "$work/C" "D"
expect_clean "D" "$work/C" "$d"

echo "slurm_test: $failures failure(s) in $((SECONDS - t_start)) s"
[ "$failures" -eq 0 ]
