#!/usr/bin/env bash
# Noise against render time, tof against Blender's Cycles (CPU), on the Lambertian Cornell box
# lit by a point light at the camera (scenes/cornell-corner.gltf with --brdf lambertian; Cycles
# set up to estimate the same image by render_cycles.py). Each renderer's relative RMSE is
# measured against its own reference of REF_SPP samples with another seed, so it is the noise
# of its estimator (the two references agree to the physics, which is not what this measures).
# For each renderer and spp it prints the render time (tof: meta.json stats.seconds, the
# render without loading; Cycles: bpy.ops.render.render), the relative RMSE, and from the
# 64 / 256 spp pair the convergence exponent a (RMSE ~ N^-a). The last lines are tof's time to
# reach Cycles' 64- and 256-spp RMSE over Cycles' time, from tof's own exponent. Each timed
# render runs RUNS times (default 5) and the fastest counts: these renders last about a second,
# and single timings scatter by 30 %.
#   tools/bench/cycles/compare.sh [TOF_BINARY] [BLENDER]   (env: W, H, THREADS, REF_SPP, RUNS)
# Needs Debian's blender (apt-get install blender); a peer for comparison, not a dependency.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
tof="${1:-$root/build/bin/tof}"
blender="${2:-blender}"
W="${W:-128}" H="${H:-96}" THREADS="${THREADS:-2}" REF_SPP="${REF_SPP:-4096}" RUNS="${RUNS:-5}"
command -v "$blender" > /dev/null || { echo "compare.sh: $blender not found (apt-get install blender)" >&2; exit 1; }
py=/usr/bin/python3
scene="$root/scenes/cornell-corner.gltf"
work="$(mktemp -d /tmp/tof-cycles.XXXXXX)"
trap 'rm -rf "$work"' EXIT
cat > "$work/rig.json" <<JSON
{ "name": "cornell-lambertian", "width": $W, "height": $H,
  "render": { "spp": 64, "max_bounces": 6, "brdf": "lambertian" } }
JSON
tof_run() {  # spp seed name
  "$tof" render "$scene" --rig "$work/rig.json" --spp "$1" --seed "$2" --threads "$THREADS" --no-exr \
    --out "$work/$3" > /dev/null 2>&1
}
cycles_run() {  # spp seed name
  "$blender" -b --factory-startup --python "$root/tools/bench/cycles/render_cycles.py" -- \
    "$scene" "$work/$3.npy" "$1" "$W" "$H" "$THREADS" "$2" 6 > "$work/$3.log" 2>&1 ||
    { cat "$work/$3.log" >&2; exit 1; }
}
echo "$(blender --version 2>/dev/null | head -1), $W x $H, $THREADS threads, references at $REF_SPP spp"
tof_run "$REF_SPP" 2 tof-ref
cycles_run "$REF_SPP" 2 cyc-ref
# Each timed render RUNS times with the same seed (the same image); the fastest run counts.
for spp in 64 256; do
  for r in $(seq "$RUNS"); do
    tof_run "$spp" 1 "tof-$spp-$r"
    cycles_run "$spp" 1 "cyc-$spp-$r"
  done
done
"$py" - "$work" "$RUNS" <<'PY'
import json, math, sys
import numpy as np
w, runs = sys.argv[1], int(sys.argv[2])
def tof(name):  # the total channel of the steady image
    m = json.load(open(f"{w}/{name}/meta.json"))
    return np.load(f"{w}/{name}/steady.npy")[0].astype(np.float64), m["stats"]["seconds"]
def cyc(name):  # the mean of rgb, tof's monochrome weight (docs/rendering.md)
    return np.load(f"{w}/{name}.npy").astype(np.float64).mean(axis=2), float(open(f"{w}/{name}.seconds").read())
def rmse(img, ref):
    return math.sqrt(np.mean((img - ref) ** 2)) / ref.mean()
rows = {}
for r, load in (("tof", tof), ("cycles", cyc)):
    ref, _ = load(f"{'tof' if r == 'tof' else 'cyc'}-ref")
    for spp in (64, 256):
        loads = [load(f"{'tof' if r == 'tof' else 'cyc'}-{spp}-{k}") for k in range(1, runs + 1)]
        rows[(r, spp)] = (rmse(loads[0][0], ref), min(sec for _, sec in loads))
print(f"{'renderer':8s} {'spp':>5s} {'seconds':>8s} {'rel RMSE':>9s}")
for (r, spp), (e, s) in rows.items():
    print(f"{r:8s} {spp:5d} {s:8.3f} {e:9.4%}")
a = {r: math.log(rows[(r, 64)][0] / rows[(r, 256)][0]) / math.log(4) for r in ("tof", "cycles")}
print(f"exponent a (RMSE ~ N^-a, 64 -> 256 spp): tof {a['tof']:.3f}, cycles {a['cycles']:.3f}")
for spp in (64, 256):
    e_c, t_c = rows[("cycles", spp)]
    e_t, t_t = rows[("tof", spp)]
    t_equal = t_t * (e_t / e_c) ** (1 / a["tof"])
    print(f"time to Cycles' {spp}-spp RMSE ({e_c:.4%}): tof {t_equal:.3f} s, Cycles {t_c:.3f} s: "
          f"ratio {t_equal / t_c:.3f}")
PY
