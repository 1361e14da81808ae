#!/usr/bin/env bash
# Checks that the README's two commands work on a fresh Debian 12 machine.
# It builds a minimal Debian 12 (bookworm, debootstrap --variant=minbase) in a folder, puts
# this repository's committed HEAD into it with git clone and runs, as root inside a chroot,
# the two commands it reads from README.md: command 1 (main job), then command 2 (tests).
# The clone is made with the host's git, so the chroot needs nothing before install-deps.sh.
# It downloads a whole system and the build dependencies from Debian's archive and takes
# about 10 minutes on 2 cores: a manual check before a release, not for CI.
# Run it as root on a Debian 12 host: deploy/fresh-machine-check.sh [--help]
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: deploy/fresh-machine-check.sh [--root DIR] [--keep] [--reuse] [--worktree]

Builds a minbase Debian 12 system in DIR with debootstrap (mirror: the one the host's apt
uses, else http://deb.debian.org/debian), mounts /proc, /sys, /dev and /dev/pts in it, puts
the project in DIR/root/flocke and runs there, with bash -c, one after the other, the two
README.md lines that start with 'deploy/install-deps.sh && ' (the first is command 1, the
main job; the second is command 2, the tests). Prints PASS/FAIL, exit code and wall time of
each, the ctest summary line and the log paths (DIR.logs/). Exits non-zero if either fails.

  --root DIR   where the system goes (default /var/tmp/flocke-fresh-check). If DIR holds a
               system made by this script it is removed and made again; a non-empty DIR
               made by anything else is refused.
  --reuse      keep an earlier complete system in DIR instead of making it again (faster,
               but not fresh: packages installed by the earlier run stay).
  --keep       keep DIR afterwards (default: remove it at the end). Mounts are always undone.
  --worktree   copy the files git tracks as they are in the working tree (uncommitted
               changes included) instead of cloning the committed HEAD.
  -h, --help   this text.
Needs root, debootstrap (installed with apt-get if missing) and Debian's archive.
EOF
}

die() { echo "fresh-machine-check: error: $*" >&2; exit 1; }

root=/var/tmp/flocke-fresh-check keep=0 reuse=0 worktree=0
while [ $# -gt 0 ]; do
  case "$1" in
    --root) [ $# -ge 2 ] || die "--root needs a folder"; root=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    --reuse) reuse=1; shift ;;
    --worktree) worktree=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
root=${root%/}
[[ $root =~ ^/[^[:space:]]+$ ]] || die "--root must be an absolute path without spaces, not '/'"
[ "$(id -u)" -eq 0 ] || die "must run as root (debootstrap, mount and chroot need it): sudo $0"
command -v apt-get >/dev/null || die "no apt-get: this script needs a Debian host"
repo=$(git -C "$(dirname "$(readlink -f "$0")")" rev-parse --show-toplevel 2>/dev/null) \
  || die "$0 is not inside a git repository (needs git and the project's clone)"
marker="$root/.flocke-fresh-check" logdir="$root.logs" src=/root/flocke

# The mirror the host's apt uses (first non-security http(s) URI), else Debian's CDN.
mirror=$( { awk '$1 == "deb" { for (i = 2; i <= NF; i++) print $i }' /etc/apt/sources.list
            awk '$1 == "URIs:" { for (i = 2; i <= NF; i++) print $i }' /etc/apt/sources.list.d/*.sources
          } 2>/dev/null | grep -E '^https?://' | grep -v -- '-security' | head -n 1 || true)
mirror=${mirror:-http://deb.debian.org/debian}

if ! command -v debootstrap >/dev/null; then
  echo "fresh-machine-check: installing debootstrap on the host (apt-get)"
  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap > /dev/null; } \
    || die "debootstrap is not installed and apt-get could not install it"
fi

still_mounted() { grep -q " $root/" /proc/mounts; }
remove_root() {
  still_mounted && die "something is still mounted under $root; unmount it first (see /proc/mounts)"
  rm -rf --one-file-system "$root"
}
mounts=()
# shellcheck disable=SC2317  # called by the EXIT trap
cleanup() {
  local i
  for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do
    umount "${mounts[i]}" 2>/dev/null || umount -l "${mounts[i]}" || echo "warning: could not unmount ${mounts[i]}" >&2
  done
  [ -f "$marker" ] || return 0
  if [ "$keep" -eq 1 ]; then echo "fresh-machine-check: kept $root (--keep)"
  elif still_mounted; then echo "warning: not removing $root: something is still mounted in it" >&2
  else echo "fresh-machine-check: removing $root (--keep keeps it)"; rm -rf --one-file-system "$root"; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

if [ -e "$root" ] && [ ! -f "$marker" ] && [ -n "$(ls -A "$root")" ]; then
  die "$root exists, is not empty and was not made by this script; choose another --root"
fi
mkdir -p "$logdir"
if [ "$reuse" -eq 1 ] && grep -qx ready "$marker" 2>/dev/null; then
  echo "fresh-machine-check: reusing the system in $root (--reuse: not fresh)"
else
  [ -e "$root" ] && { echo "fresh-machine-check: removing the earlier system in $root"; remove_root; }
  mkdir -p "$root" && echo partial > "$marker"
  echo "fresh-machine-check: debootstrap minbase bookworm from $mirror into $root (log: $logdir/debootstrap.log)"
  start=$(date +%s)
  debootstrap --variant=minbase bookworm "$root" "$mirror" > "$logdir/debootstrap.log" 2>&1 \
    || die "debootstrap failed; see the end of $logdir/debootstrap.log"
  echo ready > "$marker"
  echo "fresh-machine-check: debootstrap took $(( $(date +%s) - start )) s"
fi
cp -L /etc/resolv.conf "$root/etc/resolv.conf"
# Every installed Debian has these (the installer writes them; debootstrap does not), and
# Selenium reaches chromedriver as "localhost" (the browser tests, tests/web).
[ -s "$root/etc/hosts" ] || printf '127.0.0.1\tlocalhost\n::1\t\tlocalhost ip6-localhost ip6-loopback\n' \
  > "$root/etc/hosts"
for m in proc sys dev dev/pts; do
  case $m in
    proc) mount -t proc proc "$root/proc" ;;
    sys) mount -t sysfs sysfs "$root/sys" ;;
    *) mount --bind "/$m" "$root/$m" ;;
  esac
  mounts+=("$root/$m")
done

rm -rf --one-file-system "${root:?}$src"
if [ "$worktree" -eq 1 ]; then
  echo "fresh-machine-check: copying the tracked files of the working tree $repo (uncommitted changes INCLUDED, untracked files left out)"
  mkdir -p "$root$src"
  git -C "$repo" ls-files -z | tar -C "$repo" --null -T - -c | tar -x -C "$root$src"
else
  echo "fresh-machine-check: cloning the committed HEAD $(git -C "$repo" rev-parse --short HEAD) of $repo: uncommitted changes are NOT tested"
  dirty=$(git -C "$repo" status --porcelain | wc -l)
  [ "$dirty" -eq 0 ] || echo "fresh-machine-check:   ($dirty paths in $repo differ from HEAD and are left out)"
  git clone -q --no-hardlinks "$repo" "$root$src"
fi

mapfile -t cmds < <(grep -E '^[[:space:]]+deploy/install-deps\.sh && ' "$root$src/README.md" | sed -E 's/^[[:space:]]+//')
[ ${#cmds[@]} -ge 2 ] || die "README.md: expected two indented lines starting with 'deploy/install-deps.sh && ', found ${#cmds[@]}"

failed=0
run() {  # run NAME LABEL COMMAND: runs COMMAND in the clone inside the chroot, logs to DIR.logs/NAME.log
  local log="$logdir/$1.log" start rc=0 t
  echo "fresh-machine-check: $2: $3"
  echo "fresh-machine-check:   running, log: $log"
  start=$(date +%s)
  chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM=dumb \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    bash -c "cd $src && $3" < /dev/null > "$log" 2>&1 || rc=$?
  t=$(( $(date +%s) - start ))
  if [ "$rc" -eq 0 ]; then result=PASS; else result=FAIL failed=1; fi
  printf 'fresh-machine-check: %s %s: exit %d, wall time %dm %02ds, log %s\n' "$result" "$2" "$rc" $((t / 60)) $((t % 60)) "$log"
  if [ "$1" = tests ]; then
    echo "fresh-machine-check:   ctest: $(grep -E '[0-9]+% tests passed' "$log" | tail -n 1 || echo 'no ctest summary line')"
  fi
  [ "$rc" -eq 0 ] || { echo "fresh-machine-check:   last lines of the log:"; tail -n 15 "$log" | sed 's/^/    /'; }
}
run main "command 1 (main job)" "${cmds[0]}"
run tests "command 2 (tests)" "${cmds[1]}"
[ "$failed" -eq 0 ] && echo "fresh-machine-check: PASS: both commands" || echo "fresh-machine-check: FAIL"
exit "$failed"
