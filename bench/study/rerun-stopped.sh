#!/usr/bin/env bash
# Engine 1.2 item 4 (issue 16): rerun every job that engine 1.1 stopped on its 0.9 r overlap guard, from
# the database that holds them, with the 1.2 engine (instability bound 1.5 r, overlap statistics).
# Prints, per job, whether it finished and the largest overlap / r and 99th percentile per stage.
#   bench/study/rerun-stopped.sh data/paper-coarse.db [OUT_DIR]
# BUILD (default build/) holds the binary; JOBS runs at once (default 2); THREADS per run (default 1).
# Jobs that finished (exit 0) in an earlier invocation into the same OUT_DIR are not run again.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
db=${1:?usage: rerun-stopped.sh DB [OUT_DIR]}
out=${2:-$here/out/rerun-stopped}
bin=${BUILD:-$here/build}/cli/soilsweep
jobs=${JOBS:-2}
threads=${THREADS:-1}
mkdir -p "$out"
python3 - "$db" "$out" <<'PY'
import sqlite3, sys, os
db, out = sys.argv[1], sys.argv[2]
c = sqlite3.connect(db)
rows = c.execute("select job_key, spec_text, last_error from jobs where state = 'failed' and last_error like '%overlaps by%' order by id").fetchall()
for key, text, err in rows:
    d = os.path.join(out, key[:12])
    os.makedirs(d, exist_ok=True)
    open(os.path.join(d, "spec.textproto"), "w").write(text)
    open(os.path.join(d, "engine-1.1-error.txt"), "w").write(err + "\n")
print(f"{len(rows)} job(s) stopped on the overlap guard in {db}", file=sys.stderr)
PY
# a job with an exit status of 0 from an earlier invocation is kept (the study resumes)
for d in "$out"/*/; do [ "$(cat "${d}rc" 2>/dev/null)" = 0 ] || echo "$d"; done | xargs -r -P "$jobs" -I{} sh -c \
  "'$bin' run {}spec.textproto --quiet --out {}run --set numerics.max_overlap_fraction=0 --set numerics.threads=$threads > {}run.log 2>&1; echo \$? > {}rc"
python3 - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
ok = 0
print("job           exit  max d/r by stage (p99)")
for k in sorted(os.listdir(out)):
    d = os.path.join(out, k)
    if not os.path.isdir(d): continue
    rc = open(os.path.join(d, "rc")).read().strip()
    s = os.path.join(d, "run", "summary.json")
    stages = ""
    if os.path.exists(s):
        j = json.load(open(s))
        stages = "  ".join(f"{st['name']} {st['max_overlap_fraction']:.3f} ({st['p99_overlap_fraction']:.3f})" for st in j["stages"])
    ok += rc == "0"
    print(f"{k}  {rc:>4}  {stages}")
print(f"{ok} of {len([k for k in os.listdir(out) if os.path.isdir(os.path.join(out,k))])} finished")
PY
