#!/usr/bin/env bash
# Starts a fresh flocke-server (an empty data folder, a free port, HTTP on the next), waits until
# it is ready (DATA/admin.token exists and the port accepts), runs flocke-load against it
# with the admin token and --server-pid, then stops the server with SIGTERM.
#
#   tests/load/run_load.sh [--build DIR] [--server-bin F] [--load-bin F] [--port P]
#                          [--keep] [-- FLOCKE-LOAD OPTIONS...]
#
# e.g. tests/load/run_load.sh -- --robots 500 --seconds 60 --json
# Exit status: flocke-load's (1: --check failed, 2: it could not run), or 3 when the
# server did not start, died during the run, or did not stop cleanly on SIGTERM.
set -u

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$here/../../build"
server_bin=""
load_bin=""
port=""
keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --server-bin) server_bin="$2"; shift 2 ;;
    --load-bin) load_bin="$2"; shift 2 ;;
    --port) port="$2"; shift 2 ;;
    --keep) keep=1; shift ;;
    --) shift; break ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) break ;;
  esac
done
: "${server_bin:=$build/bin/flocke-server}"
: "${load_bin:=$build/bin/flocke-load}"
for bin in "$server_bin" "$load_bin"; do
  [ -x "$bin" ] || { echo "run_load.sh: $bin is not built" >&2; exit 3; }
done

# One descriptor per robot on each side, and some for the store: raise the soft limit
# towards the hard one when the robots need it (the server and flocke-load inherit it).
robots=500
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  case "${args[$i]}" in
    --robots) robots="${args[$((i + 1))]:-500}" ;;
    --robots=*) robots="${args[$i]#--robots=}" ;;
  esac
done
need=$((robots + 256))
soft="$(ulimit -Sn)"
if [ "$soft" != unlimited ] && [ "$soft" -lt "$need" ]; then
  hard="$(ulimit -Hn)"
  if [ "$hard" = unlimited ] || [ "$hard" -ge "$need" ]; then
    ulimit -Sn "$need"
  else
    ulimit -Sn "$hard"
    echo "run_load.sh: warning: $robots robots need $need descriptors; the hard limit is $hard" >&2
  fi
fi

data="$(mktemp -d "${TMPDIR:-/tmp}/flocke-load.XXXXXX")"
server_pid=""
cleanup() {
  if [ -n "$server_pid" ] && kill -0 "$server_pid" 2>/dev/null; then
    kill -KILL "$server_pid" 2>/dev/null
    wait "$server_pid" 2>/dev/null
  fi
  if [ "$keep" = 1 ]; then
    echo "run_load.sh: kept $data (server.log, registry.db)" >&2
  else
    rm -rf "$data"
  fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

port_accepts() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

# A port nobody listens on; the server refusing to bind it means try another.
start_server() {
  local p="$1"
  "$server_bin" --data "$data" --listen "127.0.0.1:$p" --http "127.0.0.1:$((p + 1))" \
    >>"$data/server.log" 2>&1 &
  server_pid=$!
  for _ in $(seq 1 300); do  # up to 30 s
    if ! kill -0 "$server_pid" 2>/dev/null; then
      wait "$server_pid" 2>/dev/null
      server_pid=""
      return 1
    fi
    if [ -s "$data/admin.token" ] && port_accepts "$p"; then return 0; fi
    sleep 0.1
  done
  echo "run_load.sh: the server did not get ready in 30 s" >&2
  return 2
}

started=0
for attempt in 1 2 3 4 5; do
  p="${port:-$((20000 + RANDOM % 40000))}"
  port_accepts "$p" && { [ -n "$port" ] && break; continue; }
  start_server "$p"
  case $? in
    0) started=1; port="$p"; break ;;
    2) break ;;
  esac
  [ -n "$port" ] && break  # a port given on the command line is not replaced
done
if [ "$started" != 1 ]; then
  echo "run_load.sh: flocke-server did not start; its log:" >&2
  tail -n 20 "$data/server.log" >&2
  exit 3
fi

# The HTTP port only for flocke-load's --dashboards (flocke-hostile takes no --http).
http_arg=()
for a in "$@"; do
  case "$a" in --dashboards|--dashboards=*) http_arg=(--http "127.0.0.1:$((port + 1))") ;; esac
done
"$load_bin" --server "127.0.0.1:$port" "${http_arg[@]}" \
  --token-file "$data/admin.token" --server-pid "$server_pid" "$@"
status=$?

if ! kill -0 "$server_pid" 2>/dev/null; then
  wait "$server_pid"
  echo "run_load.sh: the server died during the run (exit $?); the end of its log:" >&2
  tail -n 30 "$data/server.log" >&2
  server_pid=""
  exit 3
fi
kill -TERM "$server_pid"
stopped=0
for _ in $(seq 1 300); do  # up to 30 s: the server drains for at most 10 s
  kill -0 "$server_pid" 2>/dev/null || { stopped=1; break; }
  sleep 0.1
done
if [ "$stopped" != 1 ]; then
  echo "run_load.sh: the server did not stop within 30 s of SIGTERM" >&2
  status=3
else
  wait "$server_pid"
  server_status=$?
  server_pid=""
  if [ "$server_status" != 0 ]; then
    echo "run_load.sh: the server exited with $server_status after SIGTERM" >&2
    status=3
  fi
fi
# What the server itself complained about, if anything.
warnings="$(grep -cE '\[(warning|error|critical)\]' "$data/server.log" || true)"
closed="$(grep -c 'closed:' "$data/server.log" || true)"
if [ "${warnings:-0}" != 0 ] || [ "${closed:-0}" != 0 ]; then
  echo "run_load.sh: server log: $warnings warnings or errors, $closed connections closed by" \
    "the server; the first of them:" >&2
  grep -E '\[(warning|error|critical)\]|closed:' "$data/server.log" | head -n 5 >&2
fi
exit "$status"
