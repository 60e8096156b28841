"""Checks a `tof dataset` folder of Kinect v2 items made with noise_draws D and the outputs
frames_dn, frames_flat, frames_clean, depth_gt, mask (Dataset.NoiseDrawsOutputsAndSplit).

argv: DIR D EXPECTED_SPLITS (comma separated, sorted)."""
import json
import sys

import numpy as np

d, D, splits = sys.argv[1], int(sys.argv[2]), sys.argv[3].split(",")
idx = [json.loads(line) for line in open(d + "/index.jsonl")]
assert sorted(e["split"] for e in idx) == splits, [e["split"] for e in idx]
for e in idx:
    item = d + "/" + e["name"]
    assert e["noise_draws"] == D
    assert sorted(e["files"]) == ["depth_gt.npy", "frames_clean.npy", "frames_dn.npy", "frames_flat.npy", "mask.npy"]
    raw = np.load(item + "/frames_dn.npy")
    assert raw.dtype == np.uint16
    f = raw.astype(float)
    meta = json.load(open(item + "/meta.json"))
    clean = np.load(item + "/frames_clean.npy") / meta["sensor"]["adc_gain_e_per_dn"]  # electrons -> DN
    assert f.shape == (D,) + clean.shape
    # Sensor noise only: every draw differs, and the mean of D draws over the one shared signal
    # is sqrt(D) times nearer the clean frames than one draw.
    assert all((f[i] != f[0]).any() for i in range(1, D))
    lit = clean > 20
    e1 = np.sqrt(np.mean((f[0] - clean)[lit] ** 2))
    eD = np.sqrt(np.mean((f.mean(0) - clean)[lit] ** 2))
    print("%s %s: rms error of one draw %.3f DN, of the mean of %d %.3f DN (ratio %.3f, 1/sqrt(D) = %.3f)" %
          (e["name"], e["split"], e1, D, eD, eD / e1, D ** -0.5))
    assert eD < 1.5 * D ** -0.5 * e1, (e1, eD)
    # FLAT layout, stated here from docs/datasets.md: channel k = 3 g + q with the frequency
    # groups g = 80, 16, 120 MHz, the differential dn_q - mean_q dn rounded, FLAT's row sign.
    fl = np.load(item + "/frames_flat.npy")
    H, W = raw.shape[-2:]
    fq = meta["rig_frequencies_hz"]
    x = raw.astype(np.int64)[:, [fq.index(80e6), fq.index(16e6), fq.index(120e6)]]
    x = 3 * x - x.sum(axis=2, keepdims=True)  # 3 (dn_q - mean): never a half after dividing by 3
    want = np.sign(x) * ((np.abs(x) + 1) // 3)
    r = np.arange(H)
    sign = np.where(np.minimum(r, H - 1 - r) % 2 == 0, 1, -1)
    want = want.reshape(D, 9, H, W).transpose(0, 2, 3, 1) * sign[None, :, None, None]
    assert fl.shape == (D, H, W, 9) and fl.dtype == np.int32
    assert (fl == want).all(), np.argwhere(fl != want)[:5]
