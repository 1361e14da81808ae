#!/usr/bin/env bash
# Installs flocke-robot and its systemd unit on a Raspberry Pi 4 running Raspberry Pi OS
# Bookworm 64-bit (or Debian 12 arm64). Idempotent: a second run changes nothing it need not.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: deploy/install-pi.sh [--binary FILE] [--token-file F | --token TOKEN]
                            [--server HOST:PORT] [--brain NAME] [--no-enable | --start]
                            [--root DIR]

Installs flocke-robot on this Pi, as root:
  - enables I2C (raspi-config nonint do_i2c 0; without raspi-config, dtparam=i2c_arm=on in
    /boot/firmware/config.txt and i2c-dev in /etc/modules-load.d/); a reboot is then needed
  - installs the runtime libraries with apt-get (libprotobuf32 libgpiod2 libfmt9 libssl3
    libstdc++6 libgcc-s1 libc6 zlib1g) and i2c-tools, only what is missing
  - creates the system user flocke, in the groups i2c and gpio
  - /usr/local/bin/flocke-robot (from --binary, default build-aarch64/bin/flocke-robot, which
    deploy/build-aarch64.sh builds)
  - /etc/systemd/system/flocke-robot.service (replaced: change it with systemctl edit)
  - /etc/flocke/robot.toml and /etc/flocke/servo-calibration.txt, only if not there yet
  - /etc/flocke/robot.token, mode 0600, owner flocke, from --token-file or --token
  - /var/lib/flocke-robot (the spool), mode 0700, owner flocke
  - systemctl daemon-reload, systemctl enable flocke-robot (one session at every boot;
    not with --no-enable); started only with --start

  --binary FILE       the aarch64 flocke-robot to install
  --token-file F      the robot's token (what `flocke robot add NAME` printed), read from F
  --token TOKEN       the token itself (it shows in the process list: prefer --token-file)
                      Without either, an existing /etc/flocke/robot.token is kept.
  --server HOST:PORT  the server, written into a new robot.toml (an existing one is kept)
  --brain NAME        the brain, written into a new robot.toml
  --no-enable         do not enable the service (no session at boot): for a robot not yet
                      calibrated; enable it later with systemctl enable flocke-robot
  --start             start the service now (one session: the robot walks)
  --root DIR          install into DIR instead of / (a staging root, for tests): no apt-get,
                      raspi-config, useradd, chown or systemctl; I2C is enabled in
                      DIR/boot/firmware/config.txt only if that file exists
  -h, --help          this text
EOF
}

die() { echo "install-pi: error: $*" >&2; exit 1; }
say() { echo "install-pi: $*"; }

repo=$(cd "$(dirname "$(readlink -f "$0")")/.." && pwd)
binary="$repo/build-aarch64/bin/flocke-robot"
root="" token="" token_file="" have_token=0 server="" brain="" start=0 enable=1
while [ $# -gt 0 ]; do
  case "$1" in
    --binary) [ $# -ge 2 ] || die "--binary needs a file"; binary=$2; shift 2 ;;
    --token) [ $# -ge 2 ] || die "--token needs the token"
             [ -n "$2" ] || die "--token needs the token"
             token=$2; have_token=1; shift 2 ;;
    --token-file) [ $# -ge 2 ] || die "--token-file needs a file"; token_file=$2; shift 2 ;;
    --server) [ $# -ge 2 ] || die "--server needs HOST:PORT"; server=$2; shift 2 ;;
    --brain) [ $# -ge 2 ] || die "--brain needs a name"; brain=$2; shift 2 ;;
    --no-enable) enable=0; shift ;;
    --start) start=1; shift ;;
    --root) [ $# -ge 2 ] || die "--root needs a folder"; root=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done

# --- Checks, before anything is changed -----------------------------------------------------
staging=0
if [ -n "$root" ]; then
  [ -d "$root" ] || die "--root $root is not a folder"
  root=$(cd "$root" && pwd)
  [ "$root" != / ] || die "--root / is this system: leave --root out"
  staging=1
  [ "$start" -eq 0 ] || die "--start cannot start anything in a staging root (--root)"
else
  [ "$(id -u)" -eq 0 ] || die "run as root (sudo deploy/install-pi.sh ...)"
fi
[ "$have_token" -eq 0 ] || [ -z "$token_file" ] || die "give --token or --token-file, not both"
[ "$enable" -eq 1 ] || [ "$start" -eq 0 ] || die "give --no-enable or --start, not both"
[ -f "$binary" ] || die "no flocke-robot at $binary: build it with deploy/build-aarch64.sh, or give --binary FILE"
if [ -n "$server" ] && ! [[ $server =~ ^[^[:space:]\"]+:[0-9]+$ ]]; then
  die "--server '$server' is not HOST:PORT (such as 192.168.1.10:7433)"
fi
if [ -n "$brain" ] && ! [[ $brain =~ ^[a-z0-9._-]+$ ]]; then
  die "--brain '$brain' is not a brain name (a-z 0-9 . _ -)"
fi
if [ "$staging" -eq 0 ] && [ "$(head -c 4 "$binary" | od -An -c | tr -d ' ')" = '177ELF' ]; then
  # e_machine, bytes 18-19 of the ELF header: b7 00 is aarch64, 3e 00 x86-64.
  machine=$(od -An -tx1 -j18 -N2 "$binary" | tr -d ' ')
  case "$(uname -m):$machine" in
    aarch64:b700|x86_64:3e00) ;;
    aarch64:*) die "$binary is not an aarch64 program: build the Pi's with deploy/build-aarch64.sh" ;;
    *) say "warning: this machine is $(uname -m); $binary may not run here" ;;
  esac
fi
if [ -n "$token_file" ]; then
  [ -f "$token_file" ] || die "no token file $token_file"
  [ -r "$token_file" ] || die "cannot read the token file $token_file"
  # The first word, as flocke-robot reads it; never printed.
  token=$(awk 'NF { print $1; exit }' "$token_file")
  [ -n "$token" ] || die "the token file $token_file is empty"
  have_token=1
fi
if [ "$have_token" -eq 1 ] && ! [[ $token =~ ^[[:graph:]]+$ ]]; then
  die "the token must be one word without spaces"
fi
for f in "$repo/deploy/systemd/flocke-robot.service" "$repo/deploy/config/robot.toml" \
         "$repo/deploy/config/servo-calibration.txt"; do
  [ -f "$f" ] || die "missing $f (run this script from the Flocke repository)"
done

etc="$root/etc/flocke"
state="$root/var/lib/flocke-robot"
reboot_needed=0

# --- I2C ------------------------------------------------------------------------------------
enable_i2c_in() {  # $1: config.txt
  if grep -Eq '^[[:space:]]*dtparam=i2c_arm=on' "$1"; then
    say "I2C already enabled in $1"
  else
    printf '\n[all]\n# flocke-robot: the servo board and IMU are on I2C bus 1\ndtparam=i2c_arm=on\n' >>"$1"
    say "I2C enabled in $1 (reboot to apply)"
    reboot_needed=1
  fi
  mkdir -p "$root/etc/modules-load.d"
  if [ ! -f "$root/etc/modules-load.d/i2c-dev.conf" ]; then
    echo i2c-dev >"$root/etc/modules-load.d/i2c-dev.conf"
  fi
}
if [ "$staging" -eq 0 ] && command -v raspi-config >/dev/null; then
  if [ "$(raspi-config nonint get_i2c)" = 0 ]; then
    say "I2C already enabled"
  else
    raspi-config nonint do_i2c 0
    say "I2C enabled with raspi-config"
  fi
elif [ -f "$root/boot/firmware/config.txt" ]; then
  enable_i2c_in "$root/boot/firmware/config.txt"
elif [ -f "$root/boot/config.txt" ]; then
  enable_i2c_in "$root/boot/config.txt"
else
  say "warning: no raspi-config and no /boot/firmware/config.txt: enable I2C yourself"
fi
if [ "$staging" -eq 0 ] && [ ! -e /dev/i2c-1 ]; then reboot_needed=1; fi

# --- Packages -------------------------------------------------------------------------------
# What flocke-robot links (ldd), by Debian 12 package, and i2c-tools for i2cdetect.
packages=(libprotobuf32 libgpiod2 libfmt9 libssl3 libstdc++6 libgcc-s1 libc6 zlib1g i2c-tools)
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
fi

# --- User -----------------------------------------------------------------------------------
if [ "$staging" -eq 0 ]; then
  for g in i2c gpio; do
    if ! getent group "$g" >/dev/null; then
      groupadd --system "$g"
      say "warning: made group $g; Raspberry Pi OS's udev rules give it /dev/i2c-* and" \
          "/dev/gpiochip*, elsewhere add such a rule"
    fi
  done
  if ! id flocke >/dev/null 2>&1; then
    useradd --system --user-group --home-dir /nonexistent --no-create-home \
            --shell /usr/sbin/nologin flocke
    say "made system user flocke"
  fi
  usermod -a -G i2c,gpio flocke
fi
owner() {  # chown to flocke, except in a staging root
  [ "$staging" -eq 1 ] || chown flocke:flocke "$@"
}

# --- Files ----------------------------------------------------------------------------------
install -d -m 0755 "$root/usr/local/bin" "$root/etc/systemd/system" "$etc"
install -m 0755 "$binary" "$root/usr/local/bin/flocke-robot"
say "installed $root/usr/local/bin/flocke-robot"
install -m 0644 "$repo/deploy/systemd/flocke-robot.service" "$root/etc/systemd/system/flocke-robot.service"
say "installed $root/etc/systemd/system/flocke-robot.service"

if [ -e "$etc/robot.toml" ]; then
  say "kept $etc/robot.toml"
  [ -z "$server$brain" ] || say "warning: --server/--brain not applied: edit $etc/robot.toml"
else
  sed_args=(-e '')
  [ -z "$server" ] || sed_args+=(-e "s|^server = .*|server = \"$server\"|")
  [ -z "$brain" ] || sed_args+=(-e "s|^brain = .*|brain = \"$brain\"|")
  sed "${sed_args[@]}" "$repo/deploy/config/robot.toml" >"$etc/robot.toml.new"
  chmod 0644 "$etc/robot.toml.new"
  mv "$etc/robot.toml.new" "$etc/robot.toml"
  say "wrote $etc/robot.toml$([ -n "$server" ] && [ -n "$brain" ] || echo ': set server and brain in it')"
fi
if [ -e "$etc/servo-calibration.txt" ]; then
  say "kept $etc/servo-calibration.txt"
else
  install -m 0644 "$repo/deploy/config/servo-calibration.txt" "$etc/servo-calibration.txt"
  say "wrote $etc/servo-calibration.txt (every offset 0)"
fi

if [ "$have_token" -eq 1 ]; then
  (
    umask 077
    printf '%s\n' "$token" >"$etc/robot.token.new"
  )
  chmod 0600 "$etc/robot.token.new"
  owner "$etc/robot.token.new"
  replaced=$([ -e "$etc/robot.token" ] && echo replaced || echo wrote)
  mv "$etc/robot.token.new" "$etc/robot.token"
  say "$replaced $etc/robot.token (mode 0600)"
elif [ -e "$etc/robot.token" ]; then
  chmod 0600 "$etc/robot.token"
  owner "$etc/robot.token"
  say "kept $etc/robot.token"
else
  say "warning: no token yet: run again with --token-file F (the service fails until then)"
fi
unset token

install -d -m 0700 "$state"
owner "$state"

# --- systemd --------------------------------------------------------------------------------
if [ "$staging" -eq 0 ]; then
  systemctl daemon-reload
  if [ "$enable" -eq 1 ]; then
    systemctl enable flocke-robot.service
  else
    say "not enabled (--no-enable): sudo systemctl enable flocke-robot when the robot is ready"
  fi
  if [ "$start" -eq 1 ]; then
    if [ "$reboot_needed" -eq 1 ]; then
      say "not started: I2C was just enabled, reboot first (the session runs at boot)"
    else
      systemctl start flocke-robot.service
      say "started: journalctl -u flocke-robot -f"
    fi
  fi
fi

[ "$reboot_needed" -eq 0 ] || say "reboot for I2C (sudo reboot)"
say "done. Check the wiring: sudo -u flocke flocke-robot --config /etc/flocke/robot.toml --self-test"
