#!/usr/bin/env bash
# What a researcher would do instead of a registry, for the same brain files: commit each
# session's brain file to git (then `git gc --aggressive`), or keep a chain of
# `zstd -19 --patch-from` deltas (each file against the one before). Prints the bytes of
# each, next to flocke-dedup-bench's store figures for the same sessions.
# Usage: tests/bench/dedup_anchors.sh [build-dir] [preset] [seed]   (needs git and zstd)
set -euo pipefail
build=${1:-build}
preset=${2:-freenove-560}
seed=${3:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$build/tests/bench/flocke-dedup-bench" --preset "$preset" --seed "$seed" --files "$work/files"
files=("$work/files/$preset"-session-*.pb)

git init -q "$work/git"
for f in "${files[@]}"; do
  cp "$f" "$work/git/brain.pb"
  git -C "$work/git" add brain.pb
  git -C "$work/git" -c user.name=bench -c user.email=bench@localhost commit -q -m "$(basename "$f")"
done
git -C "$work/git" gc -q --aggressive
git_bytes=$(du -sb "$work/git/.git/objects" | cut -f1)

zstd -q -19 "${files[0]}" -o "$work/chain-000.zst"
chain_bytes=$(stat -c %s "$work/chain-000.zst")
for ((i = 1; i < ${#files[@]}; i++)); do
  zstd -q -19 --patch-from="${files[i-1]}" "${files[i]}" -o "$work/chain-$i.zst" 2>/dev/null
  chain_bytes=$((chain_bytes + $(stat -c %s "$work/chain-$i.zst")))
done

file_bytes=$(stat -c %s "${files[0]}")
echo "$preset, seed $seed: ${#files[@]} session files of ~$file_bytes bytes"
echo "  git objects after gc --aggressive: $git_bytes bytes"
echo "  zstd -19 --patch-from chain:       $chain_bytes bytes"
