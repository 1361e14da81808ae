#!/usr/bin/env bash
# Installs flocke-server (and the flocke CLI) with its systemd unit on a Debian 12 machine.
# Idempotent: a second run changes nothing it need not.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: deploy/install-server.sh [--binary FILE] [--cli FILE] [--listen HOST:PORT] [--start]
                                [--root DIR]

Installs flocke-server on this machine, as root:
  - installs the runtime libraries with apt-get (libmujoco2.2.2 libfftw3-double3
    libprotobuf32 libsqlite3-0 libssl3 libzstd1 libspdlog1.10 libfmt9 libtomlplusplus3
    libstdc++6), only what is missing
  - creates the system user flocke
  - /usr/local/bin/flocke-server (from --binary, default build/bin/flocke-server) and
    /usr/local/bin/flocke (from --cli, default build/bin/flocke, if it is there)
  - the MuJoCo bodies and scenes for training jobs in /usr/local/share/flocke/models
  - /etc/systemd/system/flocke-server.service (replaced: change it with systemctl edit)
  - /etc/flocke/server.toml, only if not there yet
  - /var/lib/flocke-server (the store and admin.token), mode 0700, owner flocke
  - systemctl daemon-reload, systemctl enable flocke-server; started only with --start

  --binary FILE       the flocke-server to install
  --cli FILE          the flocke CLI to install
  --listen HOST:PORT  the wire's address, written into a new server.toml (default there:
                      0.0.0.0:7433, the LAN)
  --start             (re)start the service now
  --root DIR          install into DIR instead of / (a staging root, for tests): no apt-get,
                      useradd, chown or systemctl
  -h, --help          this text
EOF
}

die() { echo "install-server: error: $*" >&2; exit 1; }
say() { echo "install-server: $*"; }

repo=$(cd "$(dirname "$(readlink -f "$0")")/.." && pwd)
binary="$repo/build/bin/flocke-server" cli="$repo/build/bin/flocke" cli_given=0
root="" listen="" start=0
while [ $# -gt 0 ]; do
  case "$1" in
    --binary) [ $# -ge 2 ] || die "--binary needs a file"; binary=$2; shift 2 ;;
    --cli) [ $# -ge 2 ] || die "--cli needs a file"; cli=$2; cli_given=1; shift 2 ;;
    --listen) [ $# -ge 2 ] || die "--listen needs HOST:PORT"; listen=$2; shift 2 ;;
    --start) start=1; shift ;;
    --root) [ $# -ge 2 ] || die "--root needs a folder"; root=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done

staging=0
if [ -n "$root" ]; then
  [ -d "$root" ] || die "--root $root is not a folder"
  root=$(cd "$root" && pwd)
  [ "$root" != / ] || die "--root / is this system: leave --root out"
  staging=1
  [ "$start" -eq 0 ] || die "--start cannot start anything in a staging root (--root)"
else
  [ "$(id -u)" -eq 0 ] || die "run as root (sudo deploy/install-server.sh ...)"
fi
[ -f "$binary" ] || die "no flocke-server at $binary: build it (cmake --build build --target flocke-server), or give --binary FILE"
[ "$cli_given" -eq 0 ] || [ -f "$cli" ] || die "no flocke CLI at $cli"
if [ -n "$listen" ] && ! [[ $listen =~ ^[^[:space:]\"]+:[0-9]+$ ]]; then
  die "--listen '$listen' is not HOST:PORT (such as 0.0.0.0:7433)"
fi
for f in "$repo/deploy/systemd/flocke-server.service" "$repo/deploy/config/server.toml" \
         "$repo/models/bodies" "$repo/models/scenes"; do
  [ -e "$f" ] || die "missing $f (run this script from the Flocke repository)"
done

# --- Packages: what flocke-server and flocke link (ldd), by Debian 12 package ------------------
packages=(libmujoco2.2.2 libfftw3-double3 libprotobuf32 libsqlite3-0 libssl3 libzstd1
          libspdlog1.10 libfmt9 libtomlplusplus3 libstdc++6)
if [ "$staging" -eq 0 ]; then
  missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    say "installing ${missing[*]}"
    apt-get update -q
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
  else
    say "runtime packages present"
  fi
  if ! id flocke >/dev/null 2>&1; then
    useradd --system --user-group --home-dir /nonexistent --no-create-home \
            --shell /usr/sbin/nologin flocke
    say "made system user flocke"
  fi
fi

# --- Files ----------------------------------------------------------------------------------
etc="$root/etc/flocke"
models="$root/usr/local/share/flocke/models"
install -d -m 0755 "$root/usr/local/bin" "$root/etc/systemd/system" "$etc" "$models/bodies" \
                   "$models/scenes"
install -m 0755 "$binary" "$root/usr/local/bin/flocke-server"
say "installed $root/usr/local/bin/flocke-server"
if [ -f "$cli" ]; then
  install -m 0755 "$cli" "$root/usr/local/bin/flocke"
  say "installed $root/usr/local/bin/flocke"
fi
install -m 0644 "$repo"/models/bodies/*.xml "$models/bodies/"
install -m 0644 "$repo"/models/scenes/*.xml "$models/scenes/"
say "installed the bodies and scenes in $models"
install -m 0644 "$repo/deploy/systemd/flocke-server.service" \
        "$root/etc/systemd/system/flocke-server.service"
say "installed $root/etc/systemd/system/flocke-server.service"
if [ -e "$etc/server.toml" ]; then
  say "kept $etc/server.toml"
  [ -z "$listen" ] || say "warning: --listen not applied: edit $etc/server.toml"
else
  sed_args=(-e '')
  [ -z "$listen" ] || sed_args+=(-e "s|^listen = .*|listen = \"$listen\"|")
  sed "${sed_args[@]}" "$repo/deploy/config/server.toml" >"$etc/server.toml.new"
  chmod 0644 "$etc/server.toml.new"
  mv "$etc/server.toml.new" "$etc/server.toml"
  say "wrote $etc/server.toml"
fi
install -d -m 0700 "$root/var/lib/flocke-server"
[ "$staging" -eq 1 ] || chown flocke:flocke "$root/var/lib/flocke-server"

# --- systemd --------------------------------------------------------------------------------
if [ "$staging" -eq 0 ]; then
  systemctl daemon-reload
  systemctl enable flocke-server.service
  if [ "$start" -eq 1 ]; then
    systemctl restart flocke-server.service
    say "started: journalctl -u flocke-server -f"
  fi
fi
say "done. The admin's token appears in /var/lib/flocke-server/admin.token at the first start;" \
    "as root: flocke --data /var/lib/flocke-server server status"
