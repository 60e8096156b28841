#!/usr/bin/env bash
# Output-hash regression script (docs/regression.md): runs a fixed list of tof commands at small
# sizes with fixed seeds and writes one "<sha256>  <relative path>" line per output file, JSON
# hashed after removing timing and machine fields, everything else byte for byte. The hash
# file of a refactor's result must equal the one of its starting point (tools/regress/compare.sh).
#
#   tools/regress/hash_outputs.sh [--tof build/bin/tof] [--work DIR] [--out hashes.txt] [--threads N]
#
# Run from anywhere; commands run in the repository root with relative scene paths. Exit 0 on
# success, non-zero with the failing command and its log if any command fails.
set -euo pipefail
# One brace group: bash parses the whole script before running it, so editing this file during a
# run cannot change the run.
{

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
tof="$repo/build/bin/tof"
work=""
out=""
threads=""

usage() {
  sed -n '2,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
}

while [ $# -gt 0 ]; do
  case "$1" in
    --tof|--work|--out|--threads)
      [ $# -ge 2 ] || { echo "hash_outputs.sh: $1 needs a value" >&2; exit 2; } ;;
  esac
  case "$1" in
    --tof) tof=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "hash_outputs.sh: unknown argument '$1' (expected --tof, --work, --out, --threads)" >&2; exit 2 ;;
  esac
done

die() { echo "hash_outputs.sh: $*" >&2; exit 1; }

case "$tof" in /*) ;; *) tof="$PWD/$tof" ;; esac
[ -x "$tof" ] || die "--tof $tof: not an executable (build it: cmake --build build --target tof)"
[ -x /usr/bin/python3 ] || die "/usr/bin/python3 is needed to hash the outputs"
for exe in ffmpeg ffprobe; do
  command -v "$exe" > /dev/null || die "$exe not on PATH (tof video and the MP4 hash need it; tools/setup.sh installs it)"
done
if [ -n "$threads" ]; then
  [[ "$threads" =~ ^[0-9]+$ ]] || die "--threads $threads: expected a non-negative integer"
fi

if [ -z "$work" ]; then
  work=$(mktemp -d "${TMPDIR:-/tmp}/tof-regress.XXXXXX")
else
  [ -e "$work" ] && die "--work $work: exists; give a new folder (outputs must come from this run only)"
  mkdir -p "$work"
fi
work=$(cd "$work" && pwd)
o="$work/out"      # every hashed output lives under here
logs="$work/logs"  # one log per command, not hashed
mkdir -p "$o" "$logs"
[ -n "$out" ] || out="$work/hashes.txt"
case "$out" in /*) ;; *) out="$PWD/$out" ;; esac

thr=()
[ -n "$threads" ] && thr=(--threads "$threads")

cd "$repo"
n=0
# run NAME tof-args...: runs tof, its output in logs/NAME.log; stops the script on failure.
run() {
  local name=$1; shift
  n=$((n + 1))
  printf '%3d %s\n' "$n" "tof $*" >> "$logs/commands.txt"
  if ! "$tof" "$@" > "$logs/$name.log" 2>&1; then
    echo "hash_outputs.sh: command $n failed: tof $*" >&2
    tail -n 20 "$logs/$name.log" | sed 's/^/  | /' >&2
    echo "hash_outputs.sh: full log $logs/$name.log" >&2
    exit 1
  fi
}

small=(--width 32 --height 24 --spp 4 --seed 1)

# 1. Every scene with its rig (scenes/rigs/<scene>.json, else quick.json).
for scene in scenes/*.gltf; do
  name=$(basename "$scene" .gltf)
  rig="scenes/rigs/$name.json"
  [ -f "$rig" ] || rig=scenes/rigs/quick.json
  run "render-$name" render "$scene" --rig "$rig" "${small[@]}" "${thr[@]}" --out "$o/render/$name"
done
# The default scene with a transient histogram (video, streak, eval of a render).
run render-default-transient render scenes/default.gltf --rig scenes/rigs/default.json --transient "${small[@]}" \
  "${thr[@]}" --out "$o/render/default-transient"

# 2. Measurement kinds the solvers need. A plane head-on (scenes/plane.gltf at distance d, narrow
# view) gives known ranges for calibrate.
plane() {
  echo scenes/plane.gltf --camera-position "0.1,0.2,$1" --camera-target 0.1,0.2,0 --yfov 0.05 --baseline 0,0,0 \
    --max-bounces 1
}
# multi-frequency phasor (11 uniform frequencies, two returns through the sheet)
run render-sheet render scenes/sheet_wall.gltf --rig scenes/rigs/sheet.json "${small[@]}" "${thr[@]}" \
  --out "$o/render/sheet"
# coded correlation: calibration capture at 2.5 m and a scene at 3.3 m
run render-coded-cal render $(plane 2.5) --rig scenes/rigs/coded-mseq31.json --width 8 --height 6 --spp 4 --seed 1 \
  "${thr[@]}" --out "$o/render/coded-cal"
run render-coded render $(plane 3.3) --rig scenes/rigs/coded-mseq31.json --width 8 --height 6 --spp 4 --seed 2 \
  "${thr[@]}" --out "$o/render/coded"
# impulse time series
run render-impulse render $(plane 2.0) --rig scenes/rigs/impulse-streak.json --width 6 --height 4 --spp 4 --seed 1 \
  --t-start 3.95m --bins 256 "${thr[@]}" --out "$o/render/impulse"
# fli-coded correlation (non-fluorescent plane at 4 m)
run render-fli render $(plane 4.0) --rig scenes/rigs/fli-coded.json --width 4 --height 4 --spp 4 --seed 1 \
  "${thr[@]}" --out "$o/render/fli"
# kinect-v2 raw frames (3 frequencies) for unwrap
run render-kinect render scenes/default.gltf --rig scenes/rigs/kinect-v2.json "${small[@]}" "${thr[@]}" \
  --out "$o/render/kinect"

# 3. tof calibrate on the coded capture.
mkdir -p "$o/calibrate"
run calibrate calibrate "$o/render/coded-cal" --range-m 2.5 --out "$o/calibrate/phi.json"

# 4. tof solve: every method that applies to each kind, then tof eval of each solve.
solve() {  # solve NAME RENDER tof-solve-args...
  local name=$1 input=$2; shift 2
  run "solve-$name" solve "$o/render/$input" "$@" "${thr[@]}" --out "$o/solve/$name"
  run "eval-$name" eval "$o/solve/$name" "$o/render/$input"
}
phasor_methods=(four-bucket prony mpencil esprit cadzow omp lasso nls)
for m in "${phasor_methods[@]}"; do
  k=2
  [ "$m" = four-bucket ] && k=1
  solve "sheet-$m" sheet --method "$m" --K "$k"
done
solve sheet-mpencil-auto sheet --method mpencil --K auto --K-max 3
solve sheet-fli sheet --method fli
solve sheet-unwrap sheet --method unwrap
# the phasor methods on the correlation's Fourier coefficients (four-bucket needs phase steps)
for m in "${phasor_methods[@]:1}"; do
  solve "coded-$m" coded --method "$m"
done
for s in mpencil cadzow esprit prony nls; do
  solve "coded-slo-$s" coded --method slo --subspace "$s"
done
solve coded-slo-phi coded --method slo --code "$o/calibrate/phi.json"
solve coded-slo-auto coded --method slo --K auto --K-max 3
solve unicorn-slo unicorn-plexi-wall --method slo --K 3
solve fli fli --method fli
solve fli-rho fli --method fli --rho
solve quantum-dot-fli quantum-dot-slide --method fli
solve impulse-transient impulse --method transient --K 1
solve impulse-transient-nosub impulse --method transient --K 1 --no-subsurface
solve kinect-unwrap kinect --method unwrap
solve kinect-unwrap-freenect2 kinect --method unwrap --unwrap freenect2
# tof eval of renders (range against ground truth, written into the render folder)
run eval-render-default-transient eval "$o/render/default-transient"
run eval-render-kinect eval "$o/render/kinect"

# 5. tof dataset of 4 items (manifest written here; paths relative to the manifest).
mkdir -p "$work/manifest"
cat > "$work/manifest/regress-rig.json" << 'EOF'
{
  "name": "regress",
  "width": 32,
  "height": 24,
  "frequencies_hz": [20e6, 50e6],
  "phase_steps": 4,
  "render": { "spp": 4, "max_bounces": 3, "rr_start": 2 }
}
EOF
cat > "$work/manifest/regress.json" << EOF
{
  "name": "regress",
  "seed": 7,
  "items": 4,
  "scenes": ["$repo/scenes/corner.gltf", "$repo/scenes/default.gltf"],
  "rigs": ["regress-rig.json"],
  "poses": {
    "sampler": "random",
    "position_min": [1.2, 0.6, 1.2],
    "position_max": [2.2, 1.4, 2.2],
    "target_jitter_m": 0.2,
    "yfov_deg": [40, 60]
  },
  "materials": { "albedo": [0.2, 0.9], "roughness": [0.3, 1.0] },
  "quality_spp": { "preview": 4, "final": 16 },
  "quality": "preview",
  "outputs": "all",
  "split": { "train": 0.5, "val": 0.25, "test": 0.25, "seed": 1 }
}
EOF
run dataset dataset "$work/manifest/regress.json" "${thr[@]}" --out "$o/dataset"

# 6. tof video (with its PNG frames) and tof streak on the transient render.
run video video "$o/render/default-transient" --out "$o/video/transient.mp4" --png-dir "$o/video/frames" --unwarp
run streak-png streak "$o/render/default-transient" --row 12 --out "$o/video/streak.png"
run streak-exr streak "$o/render/default-transient" --row 12 --out "$o/video/streak.exr"

# 7. Hashes.
# Written under a temporary name and renamed when complete.
if ! /usr/bin/python3 "$repo/tools/regress/hash_tree.py" "$o" "$work" "$repo" > "$out.tmp"; then
  rm -f "$out.tmp"
  die "hashing the outputs under $o failed"
fi
mv "$out.tmp" "$out"
echo "hash_outputs.sh: $n commands, $(grep -vc '^#' "$out") files hashed into $out (outputs in $o)"
exit 0
}
