#!/usr/bin/env bash
# Makes the CURVE keys of a soilsweep deployment in DIR (on the shared filesystem for Slurm):
#   DIR/scheduler.key_secret  scheduler.key     the scheduler's pair; scheduler.key goes to every peer
#   DIR/worker.key_secret     worker.key        shared by all workers of this deployment
#   DIR/client.key_secret     client.key        for submit / status / cancel / health
#   DIR/allow/{worker,client}.key                the scheduler's allow-list (--curve-allow DIR/allow)
# DIR is made mode 0700: on a shared filesystem only the owner may read the secrets.
# Usage: deploy/slurm/make-keys.sh DIR [SOILSWEEP_BIN]
set -euo pipefail
dir=${1:?usage: make-keys.sh DIR [SOILSWEEP_BIN]}
bin=${2:-${SOILSWEEP_BIN:-/usr/local/bin/soilsweep}}
umask 077
mkdir -p "$dir/allow"
chmod 700 "$dir"
for name in scheduler worker client; do
  if [ -e "$dir/$name.key_secret" ]; then
    echo "make-keys: $dir/$name.key_secret exists, kept"
  else
    "$bin" keygen "$dir/$name" >/dev/null
  fi
done
cp "$dir/worker.key" "$dir/client.key" "$dir/allow/"
chmod 644 "$dir"/*.key "$dir"/allow/*.key
echo "make-keys: keys in $dir; allow-list $dir/allow ($(ls "$dir/allow" | tr '\n' ' '))"
