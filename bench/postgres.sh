#!/usr/bin/env bash
# The PostgreSQL part of scripts/bench, run inside scripts/with-postgres (which exports
# LUXPOSE_TEST_PG_URL): a streamed run into PostgreSQL, against the SQLite figure of the
# same run, then the fleet load through three replicas sharing the database.
#   bench/postgres.sh BIN_DIR WORK_DIR RESULTS_JSON "INGEST_ARGS" "FLEET_LOAD_ARGS"
set -euo pipefail
bin=$1 work=$2 results=$3
read -r -a ingest <<<"$4"
read -r -a load <<<"$5"
repo=$(cd "$(dirname "$0")/.." && pwd)
url=$LUXPOSE_TEST_PG_URL

pids=()
stop_servers() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  pids=()
}
trap stop_servers EXIT

# start_replica N: a Release server on the shared database; appends its address to
# $targets and its pid to $pids.
targets=()
start_replica() {
  local port_file="$work/pg-port-$1"
  rm -f "$port_file"
  "$bin/server/luxpose-server" --listen 127.0.0.1:0 --db "$url" --port-file "$port_file" \
    --metrics-listen "" --max-samples-per-run 20000000 --log-level error &
  pids+=($!)
  for _ in $(seq 1 400); do
    [ -s "$port_file" ] && break
    kill -0 "${pids[-1]}" 2>/dev/null || { echo "bench: replica $1 did not start" >&2; exit 1; }
    sleep 0.05
  done
  [ -s "$port_file" ] || { echo "bench: replica $1 did not listen" >&2; exit 1; }
  targets+=("127.0.0.1:$(cat "$port_file")")
}

echo "== a streamed run into PostgreSQL (COPY), against SQLite's"
start_replica 0
"$bin/bench/luxpose-loadgen" --out "$results" ingest --target "${targets[0]}" \
  --name ingest_postgres_samples_per_s --baseline ingest_samples_per_s "${ingest[@]}"

echo "== fleet load: robot streams at 30 Hz through 3 replicas on one PostgreSQL"
start_replica 1
start_replica 2
args=()
for t in "${targets[@]}"; do args+=(--target "$t"); done
for p in "${pids[@]}"; do args+=(--pid "$p"); done
"$bin/bench/luxpose-loadgen" --out "$results" fleet-load "${args[@]}" \
  --csv "$repo/data/acteck_cw760.csv" "${load[@]}"
stop_servers
