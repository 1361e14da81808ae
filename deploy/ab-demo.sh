#!/bin/sh
# The README's main job: the brain-persistence A/B experiment (the paper's Table 5, with an
# arm C) through real robot sessions on a local flocke-server. It uses a server already
# running at $FLOCKE_SERVER (default 127.0.0.1:7433) with the token of $FLOCKE_DATA, or
# starts one on that data folder (on a free port) and stops it afterwards. Arguments go to
# `flocke ab` (default: --seeds 3); set FLOCKE_BRAIN for another brain than "demo". Each run
# passes --prepare, so on a reused data folder the head is trained two sessions further.
# Ctrl-C reaches flocke ab too (it ends its session cleanly); the server is stopped after.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${FLOCKE_BIN:-$root/build/bin}
data=${FLOCKE_DATA:-$PWD/flocke-data}
server=${FLOCKE_SERVER:-127.0.0.1:7433}
brain=${FLOCKE_BRAIN:-demo}
for program in flocke-server flocke; do
  if [ ! -x "$bin/$program" ]; then
    echo "ab-demo: $bin/$program is not built (cmake --build build --target flocke-server flocke)" >&2
    exit 1
  fi
done

started=""
stop_server() {
  if [ -n "$started" ]; then
    kill -TERM "$started" 2>/dev/null || true
    wait "$started" 2>/dev/null || true
  fi
}
trap stop_server EXIT
trap 'exit 130' INT TERM

if "$bin/flocke" --server "$server" --data "$data" --timeout 5 server status >/dev/null 2>&1; then
  echo "ab-demo: using the flocke-server at $server" >&2
else
  mkdir -p "$data"
  ready="$data/ready.$$"
  rm -f "$ready"
  "$bin/flocke-server" --data "$data" --listen 127.0.0.1:0 --http off --ready-file "$ready" \
    >>"$data/server.log" 2>&1 &
  started=$!
  i=0
  while [ ! -s "$ready" ]; do
    if ! kill -0 "$started" 2>/dev/null; then
      echo "ab-demo: flocke-server did not start; its log:" >&2
      tail -20 "$data/server.log" >&2
      started=""
      exit 1
    fi
    i=$((i + 1))
    if [ "$i" -gt 200 ]; then
      echo "ab-demo: flocke-server not ready in 20 s" >&2
      exit 1
    fi
    sleep 0.1
  done
  server="127.0.0.1:$(cut -d' ' -f1 "$ready")"
  rm -f "$ready"
  echo "ab-demo: started flocke-server on $server (data in $data)" >&2
fi

[ "$#" -gt 0 ] || set -- --seeds 3
"$bin/flocke" --server "$server" --data "$data" ab --brain "$brain" --prepare "$@"
if [ -z "$started" ]; then
  echo "ab-demo: the sessions: flocke --server $server session list --brain $brain" >&2
else
  echo "ab-demo: the history stays in $data; see it with: $bin/flocke-server --data $data &" \
    "then flocke session list --brain $brain, flocke brain log $brain" >&2
fi
echo "ab-demo: in the browser: deploy/dashboard.sh, then open" \
  "http://127.0.0.1:7434/#/ab/$brain (log in with the token in $data/admin.token)" >&2
