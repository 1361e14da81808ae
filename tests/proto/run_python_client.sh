#!/bin/sh
# Runs tests/proto/python_client.py against a real flocke-server (ctest proto.python_client):
# a fresh data folder, any free port, protoc's Python modules in a temp folder, SIGTERM at
# the end. Fails if the server, protoc or the example fails.
#   run_python_client.sh FLOCKE_SERVER PROTOC REPO
# FLOCKE_PYTHON picks the interpreter; else the first of /usr/bin/python3 and python3 on
# PATH that has google.protobuf (Debian's python3-protobuf is for /usr/bin/python3).
set -u
server=$1 protoc=$2 repo=$3
work=$(mktemp -d "${TMPDIR:-/tmp}/flocke-python-client.XXXXXX")
pid=""
cleanup() {
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then kill -KILL "$pid" 2>/dev/null; fi
  rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "run_python_client: FAILED: $*"
  if [ -s "$work/server.log" ]; then echo "--- flocke-server log:"; cat "$work/server.log"; fi
  exit 1
}

python=""
for candidate in ${FLOCKE_PYTHON:-/usr/bin/python3 python3}; do
  if "$candidate" -c "import google.protobuf" 2>/dev/null; then python=$candidate; break; fi
done
[ -n "$python" ] || fail "no python3 with google.protobuf (tried ${FLOCKE_PYTHON:-/usr/bin/python3 python3}):" \
  "run deploy/install-deps.sh, which installs python3-protobuf"
[ -x "$server" ] || fail "$server is not built: cmake --build build --target flocke-server"

mkdir "$work/gen" || fail "cannot make $work/gen"
"$protoc" --python_out="$work/gen" -I "$repo/proto" "$repo/proto/api.proto" \
  "$repo/proto/brain_state.proto" "$repo/proto/frame.proto" || fail "protoc failed"

"$server" --data "$work/data" --listen 127.0.0.1:0 --http off >"$work/server.log" 2>&1 &
pid=$!
port=""
tries=0
while [ -z "$port" ]; do
  kill -0 "$pid" 2>/dev/null || fail "flocke-server exited before listening"
  [ "$tries" -lt 300 ] || fail "flocke-server did not say it was listening within 30 s"
  port=$(sed -n 's/.* listening on 127\.0\.0\.1:\([0-9][0-9]*\).*/\1/p' "$work/server.log")
  [ -n "$port" ] || { sleep 0.1; tries=$((tries + 1)); }
done
token=$(cat "$work/data/admin.token") || fail "no $work/data/admin.token"

"$python" "$repo/tests/proto/python_client.py" --server "127.0.0.1:$port" --token "$token" \
  --proto-dir "$work/gen" --brain python-example || fail "python_client.py failed"

kill -TERM "$pid"
wait "$pid"
status=$?
pid=""
[ "$status" -eq 0 ] || fail "flocke-server exited with status $status after SIGTERM"
echo "run_python_client: passed ($python, server on port $port stopped cleanly)"
