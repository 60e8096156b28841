#!/usr/bin/python3
"""Frame noise of a transient from two independent renders, computed with numpy.

    tools/bench/frame_noise.py DIR_A DIR_B [--channel inter_reflection] [--window-bins K]
                               [--percentile 90] [--energy-fraction 0.999]

DIR_A and DIR_B are `tof render --transient` folders of the same scene and rig with different
seeds and the same histogram axis (give --t-start/--bin-width/--bins, or let both choose the same
default). The mean of the two is the estimate; its noise is the statistic of docs/rendering.md,
"Noise target": per window of K bins, r = RMS((a - b) / 2) / mean((a + b) / 2) over the pixels
where the mean is > 0, windows with fewer than max(16, 1 % of the pixels) lit or after
`energy-fraction` of the channel's energy left out, then the energy-weighted percentile.
It is a second implementation of what `tof render --noise-target` computes in C++, used to
measure the noise of fixed-spp renders (a pair at N/2 spp each is one N-spp estimate).
"""
import argparse
import json
import math
import os
import sys

import numpy as np


def load(d, channel):
    meta = json.load(open(os.path.join(d, "meta.json")))
    c = meta["channels"].index(channel)
    t = np.load(os.path.join(d, "transient.npy"), mmap_mode="r")[c]
    return meta, np.asarray(t, dtype=np.float64)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--channel", default="inter_reflection")
    ap.add_argument("--window-bins", type=int, default=1)
    ap.add_argument("--percentile", type=float, default=90)
    ap.add_argument("--energy-fraction", type=float, default=0.999)
    o = ap.parse_args()
    ma, a = load(o.a, o.channel)
    mb, b = load(o.b, o.channel)
    for k in ("start_m", "bin_width_m", "bins"):
        if ma["transient"][k] != mb["transient"][k]:
            sys.exit(f"frame_noise.py: the two renders' histogram axes differ in {k}")
    H, W, T = a.shape
    K = o.window_bins
    nw = -(-T // K)
    pad = nw * K - T
    a = np.pad(a, ((0, 0), (0, 0), (0, pad))).reshape(H * W, nw, K).sum(axis=2)
    b = np.pad(b, ((0, 0), (0, 0), (0, pad))).reshape(H * W, nw, K).sum(axis=2)
    v, e = 0.5 * (a + b), 0.5 * (a - b)
    lit = v > 0
    n = lit.sum(axis=0)
    energy = np.where(lit, v, 0).sum(axis=0)
    e2 = np.where(lit, e * e, 0).sum(axis=0)
    cum = np.cumsum(energy)
    last = int(np.searchsorted(cum, o.energy_fraction * cum[-1]))  # first window reaching it
    need = max(16, math.ceil(0.01 * H * W))
    rows = [(math.sqrt(n[j] * e2[j]) / energy[j], energy[j]) for j in range(last + 1) if n[j] >= need and energy[j] > 0]
    if not rows:
        sys.exit("frame_noise.py: no window holds enough light")
    rows.sort()
    total = sum(w for _, w in rows)
    acc = 0.0
    for r, w in rows:
        acc += w
        if acc >= o.percentile / 100 * total:
            break
    print(f"{o.channel}: frame noise {r:.4g} ({len(rows)} windows of {K} bins, "
          f"energy-weighted {o.percentile:g}th percentile) of the mean of {ma['spp']} + {mb['spp']} spp")


if __name__ == "__main__":
    main()
