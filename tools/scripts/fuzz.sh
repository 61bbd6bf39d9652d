#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan, `fuzz` preset) and runs each for
# FUZZ_SECONDS (default 10) on a copy of its seed corpus. Fails on the first crash.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds="${FUZZ_SECONDS:-10}"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
count=0
for bin in build/fuzz/fuzz/keyrig_fuzz_*; do
  name="${bin##*/keyrig_fuzz_}"
  mkdir -p "$work/$name"
  cp -r "fuzz/corpus/$name/." "$work/$name/"
  dict=()
  [ -f "fuzz/$name.dict" ] && dict=(-dict="fuzz/$name.dict")
  echo "fuzz: $name for ${seconds}s"
  "$bin" -max_total_time="$seconds" -print_final_stats=0 "${dict[@]}" "$work/$name" > "$work/$name.log" 2>&1 ||
    { tail -40 "$work/$name.log"; echo "fuzz: $name FAILED"; exit 1; }
  count=$((count + 1))
done
[ "$count" -gt 0 ] || { echo "fuzz: no targets built"; exit 1; }
echo "fuzz: $count targets ran ${seconds}s each without a crash"
