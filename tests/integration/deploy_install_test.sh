#!/usr/bin/env bash
# deploy/install-pi.sh and deploy/install-server.sh into staging roots (--root): the files
# and their modes (the token 0600), idempotence (a second run keeps robot.toml, server.toml,
# the calibration and, without a new one, the token; I2C is enabled once), that the installed
# robot.toml parses and drives a dry run, that the installed server.toml starts a server, a
# real session through the installed token file and config (what flocke-robot.service runs),
# and systemd-analyze verify on both units when systemd-analyze is there.
# Usage: deploy_install_test.sh SOURCE_DIR BIN_DIR
set -euo pipefail
src=$(cd "$1" && pwd)
bin=$(cd "$2" && pwd)
work=$(mktemp -d)
server_pid=""
cleanup() {
  if [ -n "$server_pid" ]; then kill "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "deploy_install_test: FAIL: $*" >&2; exit 1; }
ok() { echo "deploy_install_test: ok: $*"; }
mode() { stat -c %a "$1"; }
expect_mode() {  # FILE MODE
  [ -e "$1" ] || fail "$1 was not installed"
  [ "$(mode "$1")" = "$2" ] || fail "$1 has mode $(mode "$1"), expected $2"
}

pi="$src/deploy/install-pi.sh"
robot="$bin/flocke-robot"
[ -x "$robot" ] || fail "no $robot (build flocke-robot first)"

# --- install-pi.sh: usage -------------------------------------------------------------------
"$pi" --help | grep -q -- "--root DIR" || fail "install-pi.sh --help"
if "$pi" --bogus >/dev/null 2>&1; then fail "an unknown option was accepted"; fi
if "$pi" --root "$work" --binary "$work/none" >/dev/null 2>&1; then fail "a missing --binary was accepted"; fi
echo x >"$work/t"
if "$pi" --root "$work" --binary "$robot" --token a --token-file "$work/t" >/dev/null 2>&1; then
  fail "--token with --token-file was accepted"
fi
ok "install-pi.sh usage"

# --- install-pi.sh: first run ---------------------------------------------------------------
root="$work/pi"
mkdir -p "$root/boot/firmware"
printf '[all]\n#dtparam=i2c_arm=on\n' >"$root/boot/firmware/config.txt"
token1="t0k3n-first-$$-do-not-print"
"$pi" --root "$root" --binary "$robot" --token "$token1" --server 10.0.0.5:7433 --brain rex \
  >"$work/pi1.out" 2>&1 || { cat "$work/pi1.out" >&2; fail "install-pi.sh (first run)"; }
if grep -q "$token1" "$work/pi1.out"; then fail "install-pi.sh printed the token"; fi
expect_mode "$root/usr/local/bin/flocke-robot" 755
cmp -s "$robot" "$root/usr/local/bin/flocke-robot" || fail "the installed binary differs"
expect_mode "$root/etc/systemd/system/flocke-robot.service" 644
cmp -s "$src/deploy/systemd/flocke-robot.service" "$root/etc/systemd/system/flocke-robot.service" ||
  fail "the installed unit differs"
expect_mode "$root/etc/flocke/robot.toml" 644
expect_mode "$root/etc/flocke/servo-calibration.txt" 644
expect_mode "$root/etc/flocke/robot.token" 600
expect_mode "$root/var/lib/flocke-robot" 700
[ "$(cat "$root/etc/flocke/robot.token")" = "$token1" ] || fail "robot.token does not hold the token"
grep -qx 'server = "10.0.0.5:7433"' "$root/etc/flocke/robot.toml" || fail "--server not in robot.toml"
grep -qx 'brain = "rex"' "$root/etc/flocke/robot.toml" || fail "--brain not in robot.toml"
[ "$(grep -c '^dtparam=i2c_arm=on' "$root/boot/firmware/config.txt")" = 1 ] || fail "I2C not enabled in config.txt"
grep -qx i2c-dev "$root/etc/modules-load.d/i2c-dev.conf" || fail "i2c-dev not loaded at boot"
ok "install-pi.sh installs every file with its mode"

# --- install-pi.sh: again, with a new token from a file; the config is kept ------------------
echo "# edited by hand" >>"$root/etc/flocke/robot.toml"
echo "4 1.5" >>"$root/etc/flocke/servo-calibration.txt"
cp "$root/etc/flocke/robot.toml" "$work/robot.toml.before"
cp "$root/etc/flocke/servo-calibration.txt" "$work/calibration.before"
token2="t0k3n-second-$$-do-not-print"
(umask 077; printf '%s\n' "$token2" >"$work/token2")
"$pi" --root "$root" --binary "$robot" --token-file "$work/token2" --server 10.9.9.9:1 \
  >"$work/pi2.out" 2>&1 || { cat "$work/pi2.out" >&2; fail "install-pi.sh (second run)"; }
if grep -q "$token2" "$work/pi2.out"; then fail "install-pi.sh printed the token"; fi
cmp -s "$work/robot.toml.before" "$root/etc/flocke/robot.toml" || fail "a second run changed robot.toml"
cmp -s "$work/calibration.before" "$root/etc/flocke/servo-calibration.txt" ||
  fail "a second run changed the calibration"
[ "$(cat "$root/etc/flocke/robot.token")" = "$token2" ] || fail "--token-file did not replace the token"
expect_mode "$root/etc/flocke/robot.token" 600
[ "$(grep -c '^dtparam=i2c_arm=on' "$root/boot/firmware/config.txt")" = 1 ] || fail "I2C enabled twice"
# Without a token the one there stays.
"$pi" --root "$root" --binary "$robot" >"$work/pi3.out" 2>&1 || { cat "$work/pi3.out" >&2; fail "install-pi.sh (third run)"; }
[ "$(cat "$root/etc/flocke/robot.token")" = "$token2" ] || fail "a run without a token changed it"
expect_mode "$root/etc/flocke/robot.token" 600
[ -z "$(find "$root" -name '*.new')" ] || fail "left temporary files"
ok "install-pi.sh is idempotent and keeps robot.toml, the calibration and the token"

# --- The installed robot.toml with flocke-robot ---------------------------------------------
# Its paths are the Pi's (/etc/flocke, /var/lib/flocke-robot); here they point into the root,
# since --calibration must name a file that exists.
staged_toml="$work/robot.staged.toml"
sed -e "s#/etc/flocke/#$root/etc/flocke/#g" -e "s#/var/lib/flocke-robot#$root/var/lib/flocke-robot#g" \
  "$root/etc/flocke/robot.toml" >"$staged_toml"
"$root/usr/local/bin/flocke-robot" --config "$staged_toml" --help >/dev/null ||
  fail "flocke-robot --config (the installed robot.toml) --help"
cp "$staged_toml" "$work/misspelt.toml"
echo 'duraton = "60s"' >>"$work/misspelt.toml"
status=0
"$root/usr/local/bin/flocke-robot" --config "$work/misspelt.toml" --help >/dev/null 2>&1 || status=$?
[ "$status" = 2 ] || fail "a misspelt key gave exit $status, expected 2 (is the config read at all?)"
"$root/usr/local/bin/flocke-robot" --config "$staged_toml" --dry-run --offline "$work/dry" \
  --duration 0.1s >"$work/dry.out" 2>&1 || { cat "$work/dry.out" >&2; fail "a dry run with the installed robot.toml"; }
grep -q "dry run step 1 servo deg 2:" "$work/dry.out" || fail "the dry run logged no servo angles"
ok "the installed robot.toml parses and drives a dry run"

# --- install-server.sh ----------------------------------------------------------------------
srv="$src/deploy/install-server.sh"
"$srv" --help | grep -q -- "--root DIR" || fail "install-server.sh --help"
sroot="$work/server"
mkdir -p "$sroot"
server_bin="$bin/flocke-server"
have_server=0
[ -x "$server_bin" ] && [ -x "$bin/flocke" ] && have_server=1
[ "$have_server" = 1 ] || { server_bin="$work/t"; echo "deploy_install_test: no flocke-server here (a build without MuJoCo): its run is skipped"; }
cli_bin="$bin/flocke"
[ -x "$cli_bin" ] || cli_bin="$work/t"
for run in 1 2; do
  "$srv" --root "$sroot" --binary "$server_bin" --cli "$cli_bin" --listen 0.0.0.0:7433 >"$work/srv$run.out" 2>&1 ||
    { cat "$work/srv$run.out" >&2; fail "install-server.sh (run $run)"; }
  [ "$run" = 2 ] || echo "# edited by hand" >>"$sroot/etc/flocke/server.toml"
  [ "$run" = 2 ] || cp "$sroot/etc/flocke/server.toml" "$work/server.toml.before"
done
expect_mode "$sroot/usr/local/bin/flocke-server" 755
expect_mode "$sroot/usr/local/bin/flocke" 755
expect_mode "$sroot/etc/systemd/system/flocke-server.service" 644
expect_mode "$sroot/etc/flocke/server.toml" 644
expect_mode "$sroot/var/lib/flocke-server" 700
expect_mode "$sroot/usr/local/share/flocke/models/bodies/freenove.xml" 644
expect_mode "$sroot/usr/local/share/flocke/models/scenes/flat.xml" 644
cmp -s "$work/server.toml.before" "$sroot/etc/flocke/server.toml" || fail "a second run changed server.toml"
ok "install-server.sh installs every file and keeps server.toml"

# --- A real session the way flocke-robot.service runs one ----------------------------------
if [ "$have_server" = 1 ]; then
  # The installed server.toml, its folder moved into the root; any free port.
  sed -e "s#/var/lib/flocke-server#$sroot/var/lib/flocke-server#" -e 's#^listen = .*#listen = "127.0.0.1:0"#' \
      -e 's#^http = .*#http = "off"#' "$sroot/etc/flocke/server.toml" >"$work/server.staged.toml"
  FLOCKE_MODELS="$sroot/usr/local/share/flocke/models" \
    "$sroot/usr/local/bin/flocke-server" --config "$work/server.staged.toml" --ready-file "$work/ready" \
    >"$work/server.log" 2>&1 &
  server_pid=$!
  for _ in $(seq 100); do [ -s "$work/ready" ] && break; sleep 0.1; done
  [ -s "$work/ready" ] || { cat "$work/server.log" >&2; fail "flocke-server with the installed server.toml did not start"; }
  port=$(cut -d' ' -f1 "$work/ready")
  expect_mode "$sroot/var/lib/flocke-server/admin.token" 600
  cli=("$bin/flocke" --server "127.0.0.1:$port" --data "$sroot/var/lib/flocke-server")
  "${cli[@]}" brain create rex >/dev/null || fail "flocke brain create"
  (umask 077; "${cli[@]}" robot add rex-pi --brain rex >"$work/rex-pi.token" 2>/dev/null) || fail "flocke robot add"
  "$pi" --root "$root" --binary "$robot" --token-file "$work/rex-pi.token" >/dev/null 2>&1 || fail "install-pi.sh --token-file"
  sed -i "s#^server = .*#server = \"127.0.0.1:$port\"#" "$staged_toml"
  "$root/usr/local/bin/flocke-robot" --config "$staged_toml" --token-file "$root/etc/flocke/robot.token" \
    --dry-run --duration 0.2s >"$work/session.out" 2>&1 || { cat "$work/session.out" >&2; fail "a session with the installed token file"; }
  "${cli[@]}" session list --brain rex >"$work/sessions" || fail "flocke session list"
  grep -Eq '^1 +rex +rex-pi +hardware +ended +10 ' "$work/sessions" || { cat "$work/sessions" >&2; fail "the session is not listed as ended with 10 frames"; }
  [ -d "$root/var/lib/flocke-robot/spool" ] || fail "the spool is not in the state folder"
  kill "$server_pid"; wait "$server_pid" || true; server_pid=""
  ok "a session through the installed token file and robot.toml is stored"
fi

# --- systemd-analyze verify -------------------------------------------------------------------
if command -v systemd-analyze >/dev/null; then
  # ExecStart= must name an executable: point it at the staged binaries.
  for unit in "$root/etc/systemd/system/flocke-robot.service" "$sroot/etc/systemd/system/flocke-server.service"; do
    r=$(cd "$(dirname "$unit")/../../.." && pwd)
    name=$(basename "$unit")
    mkdir -p "$work/units"
    sed "s#/usr/local/bin/#$r/usr/local/bin/#g" "$unit" >"$work/units/$name"
    status=0
    systemd-analyze verify "$work/units/$name" >"$work/verify.out" 2>&1 || status=$?
    if [ "$status" != 0 ] || grep -q "$name" "$work/verify.out"; then
      cat "$work/verify.out" >&2
      fail "systemd-analyze verify $name"
    fi
  done
  ok "systemd-analyze verify passes on both units"
else
  echo "deploy_install_test: no systemd-analyze: the units are not verified"
fi
echo "deploy_install_test: PASS"
