#!/usr/bin/env bash
# Makes the CURVE keys of a soilsweep deployment on Kubernetes and writes them as three Secrets:
#   soilsweep-scheduler-keys  scheduler.key_secret, scheduler.key, client.key_secret (the probes)
#   soilsweep-worker-keys     worker.key_secret, scheduler.key
#   soilsweep-allow           worker.key, client.key: the scheduler's allow-list (--curve-allow)
# and keeps client.key_secret + scheduler.key in KEYDIR for your own submit/status/cancel.
# Usage: deploy/k8s/make-secrets.sh KEYDIR [OUT.yaml] [SOILSWEEP_BIN]; then kubectl apply -f OUT.yaml
# (default OUT: KEYDIR/secrets.yaml). Existing keys in KEYDIR are kept, so re-running only re-renders.
set -euo pipefail
dir=${1:?usage: make-secrets.sh KEYDIR [OUT.yaml] [SOILSWEEP_BIN]}
out=${2:-$dir/secrets.yaml}
bin=${3:-${SOILSWEEP_BIN:-/usr/local/bin/soilsweep}}
umask 077
mkdir -p "$dir"
for name in scheduler worker client; do
  [ -e "$dir/$name.key_secret" ] || "$bin" keygen "$dir/$name" >/dev/null
done

secret() {  # secret NAME FILE...: one Secret manifest with the files as data (base64)
  local name=$1
  shift
  printf -- '---\napiVersion: v1\nkind: Secret\nmetadata:\n  name: %s\n  labels: {app.kubernetes.io/name: soilsweep}\ntype: Opaque\ndata:\n' "$name"
  local f
  for f in "$@"; do
    printf '  %s: %s\n' "$(basename "$f")" "$(base64 -w0 <"$f")"
  done
}
{
  echo "# soilsweep CURVE keys, made by deploy/k8s/make-secrets.sh. Contains secrets: do not commit."
  secret soilsweep-scheduler-keys "$dir/scheduler.key_secret" "$dir/scheduler.key" "$dir/client.key_secret"
  secret soilsweep-worker-keys "$dir/worker.key_secret" "$dir/scheduler.key"
  secret soilsweep-allow "$dir/worker.key" "$dir/client.key"
} >"$out"
echo "make-secrets: wrote $out (kubectl apply -f $out); your client keys: $dir/client.key_secret, $dir/scheduler.key"
