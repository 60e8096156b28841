"""Independent reader of a `tof render` folder (numpy, not our C++ reader): checks every array
listed in docs/formats.md has the documented dtype and shape, and basic physical invariants.
Usage: /usr/bin/python3 check_render_outputs.py DIR  (exit 0 = all checks passed)"""
import json
import os
import sys

import numpy as np

d = sys.argv[1]
meta = json.load(open(os.path.join(d, "meta.json")))
H, W = meta["height"], meta["width"]
F = len(meta["frequencies_hz"])
C = len(meta["channels"])
Q = len(meta["phase_offsets_rad"][0]) if meta["phase_offsets_rad"] else 0  # coded, impulse: none
ch = meta["channels"]
assert ch[:3] == ["total", "direct", "inter_reflection"], ch
expected = {
    "phasors.npy": (np.complex64, (C, F, H, W)),
    "steady.npy": (np.float32, (C, H, W)),
    "frames.npy": (np.float32, tuple(meta["arrays"]["frames.npy"]["shape"])),
    "range_gt.npy": (np.float32, (H, W)),
    "depth_gt.npy": (np.float32, (H, W)),
    "distance_gt.npy": (np.float32, (H, W)),
    "normal_gt.npy": (np.float32, (H, W, 3)),
    "base_color_gt.npy": (np.float32, (H, W, 3)),
    "object_id.npy": (np.int32, (H, W)),
    "material_id.npy": (np.int32, (H, W)),
}
FR = len(meta.get("rig_frequencies_hz", meta["frequencies_hz"]))
if "range_est.npy" in meta["arrays"]:
    for n in ("amplitude_est.npy", "phase_est.npy", "range_est.npy"):
        expected[n] = (np.float32, (FR, H, W))
sensor = "frames_clean.npy" in meta["arrays"]
if sensor:
    fshape = expected["frames.npy"][1]
    expected["frames_clean.npy"] = (np.float32, fshape)
    expected["frames_electrons.npy"] = (np.float32, fshape)
    expected["saturation.npy"] = (np.uint8, fshape)
    expected["saturation_mask.npy"] = (np.uint8, (H, W))
if "returns_gt.npy" in meta["arrays"]:
    K = meta["arrays"]["returns_gt.npy"]["shape"][2]
    expected["returns_gt.npy"] = (np.float32, (H, W, K, 2))
    expected["returns_count.npy"] = (np.uint8, (H, W))
if meta["transient"] is not None:
    expected["transient.npy"] = (np.float32, (C, H, W, meta["transient"]["bins"]))
arrays = {}
for name, (dtype, shape) in expected.items():
    a = np.load(os.path.join(d, name))
    assert a.dtype == dtype, (name, a.dtype, dtype)
    assert a.shape == shape, (name, a.shape, shape)
    assert np.isfinite(a).all(), name
    arrays[name] = a

# Total = direct + inter-reflection (+ specular chains when path classes are on), within float
# rounding (docs/formats.md); bounce_2 + bounce_3 + bounce_4plus = inter_reflection.
ph, st = arrays["phasors.npy"], arrays["steady.npy"]
parts = [ch.index(n) for n in ("direct", "inter_reflection", "specular") if n in ch]
def close(a, b):
    return a.size == 0 or np.allclose(a, b, rtol=1e-5, atol=1e-6 * max(1e-30, np.abs(a).max()))
assert close(ph[0], sum(ph[i] for i in parts)) and close(st[0], sum(st[i] for i in parts))
if "bounce_2" in ch:
    b = [ch.index(n) for n in ("bounce_2", "bounce_3", "bounce_4plus")]
    assert close(st[ch.index("inter_reflection")], sum(st[i] for i in b))
# |H(f)| <= H(0) for a non-negative transient (triangle inequality).
assert (np.abs(ph[0]) <= st[0][None] * (1 + 1e-5) + 1e-30).all()
# Frames of the minimal sensor: c_q = D + A cos(theta_q - phi) with D = steady total
# (docs/conventions.md), recomputed here.
fr = arrays["frames.npy"]
for f in range(F if not sensor else 0):
    for q in range(Q):
        th = meta["phase_offsets_rad"][f][q]
        want = st[0] + np.real(ph[0, f] * np.exp(1j * th))
        assert np.allclose(fr[f, q], want, rtol=1e-5, atol=1e-6 * max(1e-30, st[0].max())), (f, q)
# Full sensor, lock-in: the noise-free electrons still carry the phase of the rendered phasor
# (gain, contrast, ambient and dark current change D and A, never phi): least-squares fit of
# D + Re(M exp(j theta_q)) to frames_clean per frequency.
if sensor and meta["arrays"]["frames.npy"]["axes"].startswith("F,Q"):
    clean = arrays["frames_clean.npy"].astype(np.float64)
    rigf = meta["rig_frequencies_hz"]
    for f, freq in enumerate(rigf):
        th = np.array(meta["phase_offsets_rad"][f])
        A = np.stack([np.ones_like(th), np.cos(th), -np.sin(th)], axis=1)
        coef, *_ = np.linalg.lstsq(A, clean[f].reshape(len(th), -1), rcond=None)
        m = (coef[1] + 1j * coef[2]).reshape(H, W)
        h = ph[0, meta["frequencies_hz"].index(freq)]
        strong = np.abs(h) > 1e-3 * np.abs(h).max()
        dphi = np.angle(m[strong] * np.conj(h[strong]))
        assert np.abs(dphi).max() < 1e-3, (freq, np.abs(dphi).max())
# Histogram sums to the steady image (every path counted once).
if "transient.npy" in arrays:
    # (paths beyond the histogram's range are counted in meta.json stats, not in bins)
    tr = arrays["transient.npy"].astype(np.float64).sum(axis=3)
    if meta["stats"].get("transient_out_of_range", 0) == 0:
        assert np.allclose(tr, st, rtol=1e-4, atol=1e-6 * max(1e-30, st.max())), np.abs(tr - st).max()
# Ground truth: depth <= distance, and hit pixels have unit normals.
hit = arrays["range_gt.npy"] > 0
assert (arrays["depth_gt.npy"][hit] <= arrays["distance_gt.npy"][hit] * (1 + 1e-6)).all()
n = np.linalg.norm(arrays["normal_gt.npy"][hit], axis=1)
assert np.allclose(n, 1, atol=1e-4)
assert (arrays["object_id.npy"][~hit] == -1).all()
# The measurement pair (docs/formats.md, "What a render folder gives"), recomputed here from
# the render's own arrays with numpy.
if os.path.exists(os.path.join(d, "measurements.json")):
    mj = json.load(open(os.path.join(d, "measurements.json")))
    mv = np.load(os.path.join(d, "measurements.npy"))
    mode = meta["sensor"].get("mode")
    if mode is None:
        assert mj["kind"] == "phasor" and mv.dtype == np.complex64, mj["kind"]
        assert np.array_equal(mv, np.moveaxis(ph[0], 0, -1))
    elif mode == "lockin":
        amp = np.load(os.path.join(d, "amplitude_est.npy"))
        pha = np.load(os.path.join(d, "phase_est.npy"))
        want = np.moveaxis(amp * np.exp(-1j * pha.astype(np.float64)), 0, -1)
        assert mj["kind"] == "phasor" and np.allclose(mv, want, rtol=1e-5, atol=1e-6 * np.abs(want).max())
    else:
        el = arrays["frames_electrons.npy"]
        assert mj["kind"] == ("correlation" if mode == "coded" else "time-series"), mj["kind"]
        assert np.array_equal(mv, np.moveaxis(el, 0, -1))
    if "noise_sigma_npy" in mj:
        sg = np.load(os.path.join(d, mj["noise_sigma_npy"]))
        assert sg.shape == (H, W) and (sg >= 0).all()
    if os.path.exists(os.path.join(d, "low_signal_mask.npy")):
        low = np.load(os.path.join(d, "low_signal_mask.npy"))
        snr = np.load(os.path.join(d, "snr.npy"))
        assert np.array_equal(low, (snr < 3).astype(np.uint8))
# No temporary files left behind.
left = [x for x in os.listdir(d) if ".tmp" in x]
assert not left, left
print("ok", d)
