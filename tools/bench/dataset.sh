#!/usr/bin/env bash
# Dataset throughput benchmark: items per hour and peak memory of
# `tof dataset` on a manifest at preview and final quality, at 1 and 2 threads, each in its own
# process (peak memory is per process) and a fresh folder. Prints a table and the ratios against
# the 1-thread preview run measured in the same invocation.
#   tools/bench/dataset.sh [MANIFEST] [TOF_BINARY]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
manifest="${1:-$root/scenes/datasets/default.json}"
tof="${2:-$root/build/bin/tof}"
work="$(mktemp -d /tmp/tof-bench-dataset.XXXXXX)"
trap 'rm -rf "$work"' EXIT
echo "manifest $manifest, $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
printf "%-8s %7s %14s %12s %10s\n" quality threads items/hour "peak MB" ratio
base=""
for quality in preview final; do
  for threads in 1 2; do
    line=$("$tof" dataset "$manifest" --out "$work/$quality-$threads" --quality "$quality" --threads "$threads" 2>/dev/null)
    rate=$(sed -E 's/.*; ([0-9.e+]+) items\/hour.*/\1/' <<<"$line")
    mem=$(sed -E 's/.*peak memory ([0-9.]+) MB.*/\1/' <<<"$line")
    [[ -n "$base" ]] || base=$rate
    printf "%-8s %7d %14.4g %12s %10.3g\n" "$quality" "$threads" "$rate" "$mem" "$(awk -v a="$rate" -v b="$base" 'BEGIN{print a/b}')"
  done
done
