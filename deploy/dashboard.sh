#!/bin/sh
# Opens the dashboard on the main job's data: starts flocke-server on ./flocke-data (or
# $FLOCKE_DATA) with its HTTP port on 127.0.0.1:7434 (or $FLOCKE_HTTP), says which page
# shows the A/B run of brain "demo" (or $FLOCKE_BRAIN), and serves until Ctrl-C. The
# token to log in with is the file DATA/admin.token; this script never prints it.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${FLOCKE_BIN:-$root/build/bin}
data=${FLOCKE_DATA:-$PWD/flocke-data}
http=${FLOCKE_HTTP:-127.0.0.1:7434}
listen=${FLOCKE_LISTEN:-127.0.0.1:7433}
brain=${FLOCKE_BRAIN:-demo}
if [ ! -x "$bin/flocke-server" ]; then
  echo "dashboard: $bin/flocke-server is not built (cmake --build build --target flocke-server)" >&2
  exit 1
fi
if [ ! -f "$data/admin.token" ]; then
  echo "dashboard: $data holds no flocke data yet: run deploy/ab-demo.sh first" >&2
  exit 1
fi
echo "dashboard: open http://$http/#/ab/$brain in a browser and log in with the token in" \
  "$data/admin.token (the fleet: http://$http/); Ctrl-C stops the server" >&2
exec "$bin/flocke-server" --data "$data" --listen "$listen" --http "$http"
