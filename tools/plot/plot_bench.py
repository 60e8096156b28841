#!/usr/bin/python3
"""Charts and the results report of `tof bench solvers` (docs/results.md).

Usage:
  /usr/bin/python3 tools/plot/plot_bench.py CSV_DIR [--fig-dir DIR] [--results FILE]
      [--commands FILE] [--repo DIR]

Reads the CSVs written by run_solvers_bench() (speed_accuracy.csv, mse_snr.csv,
stability_*.csv, run_meta.csv; any subset), draws PNG and SVG charts into --fig-dir
(default CSV_DIR/fig) and, with --results, writes the Markdown report (charts, tables, machine,
commit, command lines, the seeds' numbers side by side with ours). Needs Debian's
python3-matplotlib (and numpy); nothing else.
"""
import argparse
import csv
import math
import os
import platform
import subprocess
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "tof-results"  # identical SVG bytes on every run
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as e:  # the one dependency: say which package provides it
    sys.exit("plot_bench.py: cannot import matplotlib/numpy (%s). Install Debian's package: "
             "sudo apt-get install -y python3-matplotlib   (and run with /usr/bin/python3)" % e)

METHOD_COLORS = {
    "prony": "#1f77b4", "mpencil": "#d62728", "esprit": "#2ca02c", "cadzow": "#9467bd",
    "omp": "#ff7f0e", "lasso": "#8c564b", "nls": "#e377c2", "four-bucket": "#7f7f7f",
}

# Column documentation of every CSV (written into docs/results.md).
COLUMNS = {
    "speed_accuracy.csv": [
        ("kind", "`phasor` (uniform frequencies 20 MHz + n 10 MHz) or `coded` (31-chip M-sequence, slo solver)"),
        ("eta", "oversampling factor, N = 2 eta K + 1 (phasor kind; empty for coded)"),
        ("N", "number of frequencies (phasor) or correlation samples (coded, 59)"),
        ("K", "number of returns (3), also the K given to the solver"),
        ("method", "solver method name (`--method`)"),
        ("setting", "`default` or the one setting changed (`oversampling=16`, `max_iterations=20`, `min_phi_ratio=0.1`)"),
        ("sigma", "noise std: complex CN(0, sigma^2) per phasor sample, or real N(0, sigma^2) per coded sample"),
        ("snr_db", "mean over trials of ||clean signal||^2 / (N sigma^2) (coded: the signal minus its mean), dB"),
        ("trials", "pixels solved for the accuracy columns"),
        ("answered_rate", "fraction of pixels that returned K returns and were not refused (below-noise-floor / invalid-input)"),
        ("ok_rate", "fraction with status ok"),
        ("rmse_m", "range RMSE (m) over the returns of answered pixels, each estimate matched to a true return (circular error modulo the unambiguous range, best assignment)"),
        ("mse_m2", "rmse_m squared (m^2)"),
        ("rmse_norm", "rmse_m / unambiguous range (phasor c/2df = 14.99 m, coded c T/2 = 7.49 m)"),
        ("median_abs_err_m", "median absolute range error (m) over the same returns"),
        ("crb_rmse_m", "sqrt of the mean over trials and returns of the Cramer-Rao bound^2 (crb.h, range_crb) of the same data"),
        ("rmse_over_crb", "rmse_m / crb_rmse_m"),
        ("crb_real_amp_rmse_m", "coded kind: the same bound when the amplitudes are known to be real (the data's beta are real; omp / lasso on the real Toeplitz dictionary fit real amplitudes and can go below crb_rmse_m, which assumes complex amplitudes like the pole methods)"),
        ("mse_ratio_vs_omp", "mse_m2 / mse_m2 of omp (oversampling 8) on the same data"),
        ("seconds_per_pixel", "TIMING: wall seconds per pixel, one thread, serial loop over timing_pixels pixels, minimum over 7 passes (2 for cadzow/lasso, on a smaller batch)"),
        ("timing_pixels", "pixels in the timed batch"),
        ("speedup_vs_omp", "TIMING: seconds_per_pixel of omp (oversampling 8) / this method's"),
        ("frame_640x480_s", "TIMING: wall seconds of solve() (phasor) or solve_correlation() (coded) on a 640 x 480 frame on frame_threads TBB threads (empty: not measured)"),
        ("frame_threads", "TBB threads of the frame run"),
        ("frame_cpu_s", "TIMING: process CPU seconds (std::clock, all threads) of the same frame solve; on an idle machine the wall time would be about frame_cpu_s / frame_threads"),
    ],
    "mse_snr.csv": [
        ("eta, N, K", "oversampling factor, N = 2 eta K + 1, K = 3"),
        ("snr_db", "per-pixel SNR ||b||^2 / (N sigma^2), dB, -10..38 step 2"),
        ("method", "mpencil or cadzow"),
        ("trials", "pixels per point (5000 full, 200 quick)"),
        ("answered_rate", "fraction of pixels that returned K = 3 returns"),
        ("mse", "mean over answered pixels and returns of the squared normalised delay error (t in [0, 1), circular error <= 1/2)"),
        ("mse_db", "10 log10(mse)"),
        ("crb_mean_db", "10 log10 of the mean over pixels of the mean-over-returns CRB^2 (normalised)"),
        ("crb_median_db", "10 log10 of the median over pixels of the same (robust to the near-coincident draws)"),
        ("median_se_db", "10 log10 of the median over answered pixels of the per-pixel mean squared normalised delay error"),
    ],
    "stability_separation.csv": [
        ("method", "solver (default settings, K = 2, noise level not given)"),
        ("snr_db", "SNR of each (unit-amplitude) return per sample, 1 / sigma^2, dB"),
        ("separation_cells", "range separation of the two equal returns in resolution cells c / (2 B), B = 180 MHz (0.833 m)"),
        ("separation_m", "the same in metres"),
        ("tolerance_m", "success tolerance 0.25 min(separation, c / 2B)"),
        ("trials", "pixels per cell (400 full, 40 quick)"),
        ("success_rate", "fraction of pixels with both returns found (not refused) and each within tolerance_m"),
        ("answered_rate", "fraction that returned 2 returns and were not refused"),
        ("flagged_rate", "fraction with a status other than ok"),
        ("rmse_m", "range RMSE (m) over answered pixels"),
    ],
    "stability_amplitude.csv": [
        ("amplitude_ratio", "weaker / stronger amplitude (the weak return is nearer or farther at random); separation one cell (0.833 m), tolerance 0.208 m"),
        ("other columns", "as stability_separation.csv (snr_db is that of the strong return)"),
    ],
    "stability_order.csv": [
        ("method, snr_db", "as above"),
        ("true_K", "returns in the data (1..4; amplitudes 1, 0.7, 0.5, 0.35; at least one cell apart)"),
        ("assumed_K", "K given to the solver (1..5) or `auto` (MDL, K_max = 5)"),
        ("success_rate", "fixed K: every matched return (all true ones if assumed >= true, else all estimates) within 0.25 cell; auto: right K and every return within 0.25 cell"),
        ("k_correct_rate", "fraction with the number of returns found == true_K"),
        ("mean_k_found", "mean number of returns found"),
        ("flagged_rate", "fraction with a status other than ok"),
    ],
    "unwrap.csv": [
        ("method", "`freenect2` (libfreenect2's Kinect v2 scheme, the baseline) or `lattice` (solvers/unwrap.h)"),
        ("amplitudes", "amplitudes at 16 / 80 / 120 MHz"),
        ("sigma, snr_db", "complex noise std per frequency; -20 log10(sigma)"),
        ("pixels", "one return per pixel, range uniform over the 18.737 m unambiguous range"),
        ("wrap_error_rate", "fraction with |error| > 0.31 m (a quarter of the 120 MHz wrap), flagged or not"),
        ("flagged_rate", "fraction with a status other than ok (k-uncertain: low confidence)"),
        ("wrong_unflagged_rate", "fraction wrong and not flagged"),
        ("median_abs_error_m", "median |error|"),
        ("us_per_px", "TIMING: one thread"),
        ("wrap_error_ratio_to_freenect2", "wrap_error_rate / the freenect2 rate on the same data (empty when that is 0 and ours is not)"),
    ],
    "*_breakdown.csv": [
        ("method", "solver"),
        ("quantity", "`breakdown_snr_db`: lowest SNR of the grid from which on (all larger SNRs) success >= 0.9; `min_separation_cells` / `min_amplitude_ratio`: smallest value from which on (all larger values) success >= 0.9"),
        ("condition", "the fixed parameter (`separation_cells=1`, `snr_db=30`, `amplitude_ratio=0.1`)"),
        ("value", "the threshold; empty: success never stays >= 0.9 on the grid"),
    ],
    "run_meta.csv": [
        ("key, value", "mode (quick/full), seed, threads, commit (of the bench binary; -dirty: built with uncommitted changes), loadavg_start / loadavg_end (1-minute load average, /proc/loadavg), seconds_<experiment> and seconds_total (wall time) of the last invocation"),
    ],
}


EXPERIMENTS = [
    "All data are synthetic with known returns; noise from per-trial generators seeded by (seed, experiment, "
    "point, trial) (bench/solvers/bench_util.h), so every accuracy column is the same for any thread count. "
    "Range errors are circular (modulo the unambiguous range) after the best assignment of estimates to true returns.",
    "",
    "- `speed_accuracy` (bench/solvers/speed_accuracy.cpp): K = 3. *Phasor*: N = 2 eta K + 1 (eta = 1..5) uniform "
    "frequencies 20 MHz + n 10 MHz, ranges uniform over the unambiguous range 14.99 m with at least one resolution "
    "cell c / (2 (N-1) df) between returns, amplitudes 1, 0.6, 0.45, complex noise sigma = 0.01. *Coded* (ICASSP "
    "2014): the 31-chip M-sequence (thesis eq. 4.15), T = 50 ns, Omega = 29, N = 59 samples, Ts = T / N, "
    "phi-hat_m = |p-hat_m|^2, ranges uniform over c T / 2 = 7.49 m at least 0.749 m apart, beta = 1, 0.6, 0.45, "
    "offset 0.5, real sample noise sigma_y = 2.5e-3 and 2.5e-4, solved by SloSolver (pole methods on b_m, "
    "m = 1..18; omp / lasso on the Toeplitz dictionary). Every method with its default settings plus the settings "
    "that trade time for accuracy (OMP / LASSO grid oversampling, Cadzow iterations, the slo phi-hat cut-off). "
    "The CRB is range_crb (crb.h) on the same draws (coded: b_m = V^+ y, m = 1..29, noise sigma_y^2 / N, gains phi-hat_m). "
    "Timing: one thread, a serial batch, minimum over passes; the 640 x 480 frame runs solve() / solve_correlation() "
    "on all TBB threads for mpencil and omp (phasor eta = 3) and slo mpencil (quick mode; full mode adds prony, "
    "esprit, nls, slo omp).",
    "- `mse_snr` (mse_snr.cpp): thesis Fig. 4-2(a): b_m = sum_k beta_k exp(-j w0 m t_k), m = 1..N, N = 2 eta K + 1, "
    "K = 3, t_k uniform in [0, 1) without a minimum separation, beta_k uniform in [0.5, 1], SNR = ||b||^2 / (N sigma^2) "
    "from -10 to 38 dB, matrix pencil against Cadzow (default settings), 5000 trials per point (full) or 200 (quick).",
    "- `stability_separation`, `stability_amplitude`, `stability_order` (stability.cpp): N = 19 frequencies 20..200 MHz, "
    "resolution cell c / 2B = 0.833 m; SNR = 1 / sigma^2 per sample (the strongest return has amplitude 1), 0..60 dB; "
    "two equal returns from 2 cells down to 0.1 cell apart (tolerance 0.25 min(separation, cell)); two returns one "
    "cell apart with amplitude ratio 1 down to 1e-3 (tolerance 0.25 cell); true K = 1..4 (amplitudes 1, 0.7, 0.5, 0.35) "
    "against assumed K = 1..5 and auto (MDL, K_max = 5) at 10..40 dB. 400 trials per cell (full) or 40 (quick). "
    "A breakdown threshold is where the success rate stays >= 0.9 for every better condition of the grid.",
]


def read_csv(path):
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def fnum(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def save(fig, fig_dir, name):
    os.makedirs(fig_dir, exist_ok=True)
    out = []
    for ext in ("png", "svg"):
        p = os.path.join(fig_dir, name + "." + ext)
        fig.savefig(p, dpi=110 if ext == "png" else None, bbox_inches="tight",
                    metadata={"Date": None} if ext == "svg" else None)
        out.append(p)
    plt.close(fig)
    return out


def label(r):
    return r["method"] + ("" if r["setting"] == "default" else "[" + r["setting"] + "]")


def pareto(points):
    """Points (t, e) not dominated by another (smaller or equal time and error)."""
    front = []
    for p in sorted(points):
        if not front or p[1] < front[-1][1]:
            front.append(p)
    return front


def plot_speed_accuracy(rows, fig_dir):
    groups = []
    for eta in sorted({r["eta"] for r in rows if r["kind"] == "phasor"}, key=int):
        groups.append(("phasor, eta = %s, N = %s" % (eta, next(r["N"] for r in rows if r["eta"] == eta)),
                       [r for r in rows if r["kind"] == "phasor" and r["eta"] == eta]))
    for sigma in sorted({r["sigma"] for r in rows if r["kind"] == "coded"}, key=float, reverse=True):
        groups.append(("coded (M-sequence, N = 59, slo), sigma_y = %s" % sigma,
                       [r for r in rows if r["kind"] == "coded" and r["sigma"] == sigma]))
    n = len(groups)
    cols = 3
    nrows = int(math.ceil(n / cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(5.2 * cols, 4.3 * nrows), squeeze=False)
    for ax, (title, rs) in zip(axes.flat, groups):
        pts = []
        for r in rs:
            t, e = fnum(r["seconds_per_pixel"]), fnum(r["rmse_m"])
            if not (t > 0 and e > 0):
                continue
            pts.append((t, e))
            ax.scatter([t], [e], color=METHOD_COLORS.get(r["method"], "k"), s=36, zorder=3,
                       marker="o" if r["setting"] == "default" else "s")
            ax.annotate(label(r), (t, e), fontsize=6.5, xytext=(3, 3), textcoords="offset points")
        front = pareto(pts)
        if front:
            ax.plot([p[0] for p in front], [p[1] for p in front], "k--", lw=1, zorder=2, label="Pareto front")
            ax.scatter([p[0] for p in front], [p[1] for p in front], facecolors="none", edgecolors="k", s=110, zorder=4)
        crb = fnum(rs[0]["crb_rmse_m"]) if rs else float("nan")
        if crb > 0:
            ax.axhline(crb, color="g", lw=1.2, label="Cramer-Rao bound (rms)")
        crb_real = fnum(rs[0].get("crb_real_amp_rmse_m")) if rs else float("nan")
        if crb_real > 0:
            ax.axhline(crb_real, color="g", ls=":", lw=1.2, label="CRB, real amplitudes")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("seconds per pixel (1 thread)")
        ax.set_ylabel("range RMSE (m)")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle("Speed against accuracy, K = 3 (o: default setting, s: changed setting)")
    return save(fig, fig_dir, "speed_accuracy")


def plot_mse_snr(rows, fig_dir):
    fig, axes = plt.subplots(1, 2, figsize=(15, 5.8))
    etas = sorted({int(r["eta"]) for r in rows})
    cmap = plt.get_cmap("viridis")
    for ax, key, title in ((axes[0], "mse_db", "mean over trials (the thesis' MSE)"),
                           (axes[1], "median_se_db", "median over trials of the squared error")):
      for i, eta in enumerate(etas):
        c = cmap(i / max(1, len(etas) - 1) * 0.9)
        for method, ls, mk in (("mpencil", "-", "o"), ("cadzow", "--", "s")):
            rs = [r for r in rows if int(r["eta"]) == eta and r["method"] == method]
            rs.sort(key=lambda r: int(r["snr_db"]))
            ax.plot([int(r["snr_db"]) for r in rs], [fnum(r.get(key)) for r in rs], ls, marker=mk, ms=3,
                    color=c, label="%s eta=%d (N=%s)" % (method, eta, rs[0]["N"] if rs else "?"))
        rs = sorted([r for r in rows if int(r["eta"]) == eta and r["method"] == "mpencil"], key=lambda r: int(r["snr_db"]))
        ax.plot([int(r["snr_db"]) for r in rs], [fnum(r["crb_median_db"]) for r in rs], ":", color=c, lw=1)
      ax.set_xlabel("SNR (dB)")
      ax.set_ylabel("squared error of normalised delays (dB)")
      ax.set_title(title + "; dotted: median CRB", fontsize=10)
      ax.grid(True, alpha=0.3)
      ax.legend(fontsize=7, ncol=2)
    fig.suptitle("MSE against SNR, K = 3, N = 2 eta K + 1, delays uniform in [0, 1) (thesis Fig. 4-2(a))")
    return save(fig, fig_dir, "mse_snr")


def heatmaps(rows, xkey, ykey, title, xlabel, ylabel, fig_dir, name, xfmt=str):
    methods = list(dict.fromkeys(r["method"] for r in rows))
    xs = list(dict.fromkeys(r[xkey] for r in rows))
    ys = sorted({r[ykey] for r in rows}, key=float)
    cols = 4
    nrows = int(math.ceil(len(methods) / cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.6 * nrows), squeeze=False)
    im = None
    for ax, m in zip(axes.flat, methods):
        z = np.full((len(ys), len(xs)), np.nan)
        for r in rows:
            if r["method"] == m:
                z[ys.index(r[ykey]), xs.index(r[xkey])] = fnum(r["success_rate"])
        im = ax.imshow(z, origin="lower", aspect="auto", vmin=0, vmax=1, cmap="RdYlGn")
        ax.set_xticks(range(len(xs)))
        ax.set_xticklabels([xfmt(x) for x in xs], rotation=60, fontsize=7)
        ax.set_yticks(range(len(ys)))
        ax.set_yticklabels(ys, fontsize=7)
        ax.set_title(m, fontsize=10)
        ax.set_xlabel(xlabel, fontsize=8)
        ax.set_ylabel(ylabel, fontsize=8)
    for ax in list(axes.flat)[len(methods):]:
        ax.axis("off")
    fig.subplots_adjust(hspace=0.55, wspace=0.3)
    if im is not None:
        fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.8, label="success rate")
    fig.suptitle(title)
    return save(fig, fig_dir, name)


def plot_order(rows, fig_dir):
    methods = list(dict.fromkeys(r["method"] for r in rows))
    snrs = sorted({r["snr_db"] for r in rows}, key=float)
    assumed = list(dict.fromkeys(r["assumed_K"] for r in rows))
    trues = sorted({r["true_K"] for r in rows}, key=int)
    fig, axes = plt.subplots(len(snrs), len(methods), figsize=(2.3 * len(methods), 2.2 * len(snrs)), squeeze=False)
    im = None
    for i, s in enumerate(snrs):
        for j, m in enumerate(methods):
            ax = axes[i][j]
            z = np.full((len(trues), len(assumed)), np.nan)
            for r in rows:
                if r["method"] == m and r["snr_db"] == s:
                    z[trues.index(r["true_K"]), assumed.index(r["assumed_K"])] = fnum(r["success_rate"])
            im = ax.imshow(z, origin="lower", vmin=0, vmax=1, cmap="RdYlGn")
            ax.set_xticks(range(len(assumed)))
            ax.set_xticklabels(assumed, fontsize=6)
            ax.set_yticks(range(len(trues)))
            ax.set_yticklabels(trues, fontsize=6)
            if i == 0:
                ax.set_title(m, fontsize=9)
            if j == 0:
                ax.set_ylabel("%s dB\ntrue K" % s, fontsize=8)
            if i == len(snrs) - 1:
                ax.set_xlabel("assumed K", fontsize=8)
    if im is not None:
        fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.6, label="success rate")
    fig.suptitle("Stability over the assumed number of returns (auto = MDL, K_max 5)")
    return save(fig, fig_dir, "stability_order")


def breakdown_table(sep_bd, amp_bd, order):
    """Rows of the per-method breakdown table (strings)."""
    def get(rows, m, q, cond):
        for r in rows or []:
            if r["method"] == m and r["quantity"] == q and r["condition"] == cond:
                return r["value"] or "never"
        return "n/a"
    methods = list(dict.fromkeys(r["method"] for r in (sep_bd or []) + (amp_bd or [])))
    header = ["method", "breakdown SNR (dB) at sep 2 / 1 / 0.5 cell", "min separation (cells) at 20 / 40 / 60 dB",
              "min amplitude ratio at 20 / 40 / 60 dB", "auto-K right (30 dB, true K 1..4)"]
    table = []
    for m in methods:
        auto = [fnum(r["k_correct_rate"]) for r in (order or []) if r["method"] == m and r["assumed_K"] == "auto"
                and r["snr_db"] == "30"]
        table.append([
            m,
            " / ".join(get(sep_bd, m, "breakdown_snr_db", "separation_cells=%s" % s) for s in ("2", "1", "0.5")),
            " / ".join(get(sep_bd, m, "min_separation_cells", "snr_db=%s" % s) for s in ("20", "40", "60")),
            " / ".join(get(amp_bd, m, "min_amplitude_ratio", "snr_db=%s" % s) for s in ("20", "40", "60")),
            ("%.0f %%" % (100 * sum(auto) / len(auto))) if auto else "n/a",
        ])
    return header, table


def plot_breakdown(header, table, fig_dir):
    fig, ax = plt.subplots(figsize=(14, 0.45 * (len(table) + 2)))
    ax.axis("off")
    t = ax.table(cellText=table, colLabels=header, loc="center", cellLoc="center")
    t.auto_set_font_size(False)
    t.set_fontsize(8)
    t.scale(1, 1.4)
    ax.set_title("Breakdown thresholds (success >= 0.9 from there on)")
    return save(fig, fig_dir, "breakdown")


def md_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def sh(cmd, cwd=None):
    try:
        return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=True).stdout.strip()
    except Exception:
        return "unknown"


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def g(v, fmt="%.3g"):
    x = fnum(v)
    return fmt % x if x == x else "-"


# The scene sections (tools/plot/plot_scenes.py) go between these markers, which the report
# opens with: the seed scenes' every-layer scores lead it, the solver benchmark follows. The
# block already in the file is kept until plot_scenes.py replaces it.
SCENES_BEGIN = "<!-- scenes:begin (tools/plot/plot_scenes.py) -->"
SCENES_END = "<!-- scenes:end -->"


def kept_block(path, begin, end):
    """The block between the markers begin and end in the report at path (empty when absent)."""
    old = open(path).read() if os.path.exists(path) else ""
    if begin in old and end in old:
        return begin + old.split(begin, 1)[1].split(end, 1)[0] + end
    return begin + "\n" + end


def kept_scene_sections(path):
    return kept_block(path, SCENES_BEGIN, SCENES_END)


# The renderer's benchmark (`tof bench render`, measured by hand: docs/rendering.md, "Sampler"
# and "Benchmark") sits between these markers after the scene sections; kept as it is.
RENDER_BEGIN = "<!-- renderer:begin (tof bench render; kept by tools/plot/plot_bench.py) -->"
RENDER_END = "<!-- renderer:end -->"


def kept_render_section(path):
    return kept_block(path, RENDER_BEGIN, RENDER_END)


def write_results(path, csv_dir, fig_dir, data, figs, commands_file, repo):
    rel = lambda p: os.path.relpath(p, os.path.dirname(os.path.abspath(path)))
    sa, ms, meta = data.get("speed_accuracy"), data.get("mse_snr"), data.get("run_meta")
    L = [kept_scene_sections(path), "", kept_render_section(path), "", "# Results: solvers benchmark (`tof bench solvers`)", "",
         "Generated by `tools/plot/results.sh` (i.e. `/usr/bin/python3 tools/plot/plot_bench.py %s --results %s`) "
         "from the CSVs in `%s`; do not edit by hand. Data: synthetic mixed pixels with known returns "
         "(bench/solvers/, docs of each experiment in the source headers and below)." % (
             os.path.relpath(csv_dir, repo), os.path.relpath(path, repo), os.path.relpath(csv_dir, repo)), ""]
    commit = sh(["git", "rev-parse", "HEAD"], cwd=repo)
    # The report's own inputs (docs/) are expected to differ from HEAD while it is regenerated.
    dirty = sh(["git", "status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)docs"], cwd=repo)
    L += ["## Machine and run", "",
          "- CPU: %s, nproc = %s, %s %s" % (cpu_model(), os.cpu_count(), platform.system(), platform.release()),
          "- commit of the report: `%s`%s" % (commit, " (working tree had uncommitted changes)" if dirty not in ("", "unknown") else "")]
    if meta:
        kv = {r["key"]: r["value"] for r in meta}
        if kv.get("commit"):
            L.append("- bench binary commit of the last invocation: `%s`%s; experiments it did not run keep the CSVs "
                     "of the earlier invocations listed below" % (
                         kv["commit"], " (built from a tree with uncommitted changes)"
                         if kv["commit"].endswith("-dirty") else ""))
        L.append("- last bench invocation: mode %s, seed %s, %s TBB threads, load average %s at start / %s at end, "
                 "wall time %s s (%s)" % (
            kv.get("mode"), kv.get("seed"), kv.get("threads"), kv.get("loadavg_start", "?"), kv.get("loadavg_end", "?"),
            g(kv.get("seconds_total"), "%.0f"),
            ", ".join("%s %s s" % (k[8:], g(v, "%.0f")) for k, v in kv.items() if k.startswith("seconds_") and k != "seconds_total")))
    L += shared_machine_note(kv)
    if commands_file and os.path.exists(commands_file):
        with open(commands_file) as f:
            cmds = [c.rstrip() for c in f if c.strip()]
        L += ["", "Command lines used:", "", "```"] + cmds + ["```"]
    L.append("")

    # Headline: the seeds' numbers side by side with ours.
    L += ["## The seeds' numbers and ours", ""]
    rows = []
    def find(kind, method, setting="default", eta="", sigma=None):
        for r in sa or []:
            if r["kind"] == kind and r["method"] == method and r["setting"] == setting and \
                    (kind == "coded" or r["eta"] == eta) and (sigma is None or r["sigma"] == sigma):
                return r
        return None
    sigmas = sorted({r["sigma"] for r in sa or [] if r["kind"] == "coded"}, key=float, reverse=True)
    for sg in sigmas:
        co, cl = find("coded", "omp", sigma=sg), find("coded", "lasso", sigma=sg)
        # The seeds' pipeline (DFT, division by phi-hat, matrix pencil) and ours with the
        # real-amplitude ML refinement (docs/solvers.md, slo).
        for name, setting in (("matrix pencil (the seeds' pipeline)", "real_amplitudes=0"),
                              ("matrix pencil + real-amplitude refinement", "default")):
            cm = find("coded", "mpencil", setting=setting, sigma=sg)
            if not (cm and co):
                continue
            rows.append(["%s speed-up over OMP (coded, N = 59, sigma_y = %s)" % (name, sg), "16.7x (Matlab, 961 pixels)",
                         "%.1fx (%s vs %s us/pixel)" % (fnum(co["seconds_per_pixel"]) / fnum(cm["seconds_per_pixel"]),
                                                       g(fnum(cm["seconds_per_pixel"]) * 1e6), g(fnum(co["seconds_per_pixel"]) * 1e6))])
            rows.append(["MSE %s / OMP (coded, sigma_y = %s)" % (name, sg), "5.5e-3 / 4.7e-2 (ratio 0.117; units not stated)",
                         "%s / %s m^2 (ratio %s); RMSE / real-amplitude CRB %s" % (
                             g(cm["mse_m2"]), g(co["mse_m2"]), g(cm["mse_ratio_vs_omp"]),
                             g(fnum(cm["rmse_m"]) / fnum(cm["crb_real_amp_rmse_m"])) if cm.get("crb_real_amp_rmse_m") else "-")])
        cm = find("coded", "mpencil", setting="real_amplitudes=0", sigma=sg) or find("coded", "mpencil", sigma=sg)
        if cm and co:
            rows.append(["time per pixel: OMP, matrix pencil (coded, sigma_y = %s)" % sg, "~0.03 s, ~0.002 s (Matlab)",
                         "%s s, %s s" % (g(co["seconds_per_pixel"]), g(cm["seconds_per_pixel"]))])
        if cl:
            rows.append(["LASSO time per pixel (coded, sigma_y = %s)" % sg, "689.40 s (Matlab)", "%s s" % g(cl["seconds_per_pixel"])])
    cm = find("coded", "mpencil", sigma=sigmas[0]) if sigmas else None
    pm, po, pl = find("phasor", "mpencil", eta="3"), find("phasor", "omp", eta="3"), find("phasor", "lasso", eta="3")
    if pm and po:
        rows.append(["target: mpencil < 5 us/pixel, K = 3, eta = 3 (phasor N = 19)", "-",
                     "%s us/pixel" % g(fnum(pm["seconds_per_pixel"]) * 1e6)])
        rows.append(["mpencil speed-up over OMP, and MSE ratio (phasor eta = 3; not the 16.7x comparison, which is the "
                     "coded case above: OMP's dictionary is small at N = 19)", "-",
                     "%.1fx, MSE ratio %s" % (fnum(po["seconds_per_pixel"]) / fnum(pm["seconds_per_pixel"]), g(pm["mse_ratio_vs_omp"]))])
        if pl:
            rows.append(["LASSO time per pixel (phasor eta = 3)", "-", "%s s" % g(pl["seconds_per_pixel"])])
        if pm.get("frame_640x480_s"):
            rows.append(["target: 640 x 480 frame < 1 s on 2 cores (mpencil, N = 19)", "-",
                         "%s s wall on %s threads; CPU %s s, i.e. ~%s s on idle cores" % (
                             g(pm["frame_640x480_s"]), pm["frame_threads"], g(pm.get("frame_cpu_s")),
                             g(fnum(pm.get("frame_cpu_s")) / max(1.0, fnum(pm["frame_threads"]))))])
    if cm and cm.get("frame_640x480_s"):
        rows.append(["640 x 480 coded frame (slo mpencil, N = 59)", "-", "%s s wall on %s threads; CPU %s s, i.e. ~%s s on idle cores" % (
            g(cm["frame_640x480_s"]), cm["frame_threads"], g(cm.get("frame_cpu_s")),
            g(fnum(cm.get("frame_cpu_s")) / max(1.0, fnum(cm["frame_threads"]))))])
    if ms:
        def mse_at(method, eta, snr):
            for r in ms:
                if r["method"] == method and r["eta"] == str(eta) and r["snr_db"] == str(snr):
                    return g(r["mse_db"], "%.1f")
            return "-"
        rows.append(["Fig. 4-2(a): MSE (dB) at 10 / 30 dB, eta = 1 (mpencil; cadzow)", "curves only (MSE falls with eta and SNR)",
                     "%s / %s; %s / %s" % (mse_at("mpencil", 1, 10), mse_at("mpencil", 1, 30), mse_at("cadzow", 1, 10), mse_at("cadzow", 1, 30))])
        rows.append(["Fig. 4-2(a): MSE (dB) at 10 / 30 dB, eta = 5 (mpencil; cadzow)", "curves only",
                     "%s / %s; %s / %s" % (mse_at("mpencil", 5, 10), mse_at("mpencil", 5, 30), mse_at("cadzow", 5, 10), mse_at("cadzow", 5, 30))])
    L.append(md_table(["quantity", "seeds (thesis ch. 4 / ICASSP 2014)", "ours (this run)"], rows))
    L += ["", "The paper's MSE is between delay vectors in unstated units on one real scene; ours is the range MSE in m^2 "
          "on synthetic data with delays uniform (off-grid) over the period, so only the ratio is comparable. Our OMP is "
          "compiled C++ on an 8x oversampled grid, not Matlab: the speed-up is measured against a much faster baseline.", ""]

    if sa:
        L += ["## Speed against accuracy", "", "![speed against accuracy](%s)" % rel(figs["speed_accuracy"]), "",
              "Baseline of the ratios: omp (oversampling 8) on the same data in the same run.", ""]
        hdr = ["kind", "N", "sigma", "method", "us/pixel", "RMSE (m)", "RMSE/CRB", "t_omp / t", "MSE / MSE_omp", "answered", "frame 640x480 (s)"]
        body = [[r["kind"], r["N"], r["sigma"], label(r), g(fnum(r["seconds_per_pixel"]) * 1e6), g(r["rmse_m"]), g(r["rmse_over_crb"]),
                 g(r["speedup_vs_omp"]), g(r["mse_ratio_vs_omp"]), g(r["answered_rate"], "%.3f"),
                 g(r["frame_640x480_s"]) if r["frame_640x480_s"] else ""] for r in sa]
        L += [md_table(hdr, body), ""]
    if ms:
        L += ["## MSE against SNR (thesis Fig. 4-2(a))", "", "![MSE against SNR](%s)" % rel(figs["mse_snr"]), "",
              "Left: the mean over trials, as the thesis plots it; it flattens at high SNR because a fraction of the "
              "uniform draws has two delays closer than any method resolves (no minimum separation, as in the thesis). "
              "Right: the median per-trial squared error, which follows the (median) Cramer-Rao bound.", ""]
    if "stability_separation" in figs:
        L += ["## Stability maps", "", "Two equal returns against separation and SNR:", "",
              "![separation](%s)" % rel(figs["stability_separation"]), ""]
    if "stability_amplitude" in figs:
        L += ["Two returns one cell apart against amplitude ratio and SNR:", "", "![amplitude](%s)" % rel(figs["stability_amplitude"]), ""]
    if "stability_order" in figs:
        L += ["Assumed K against true K:", "", "![order](%s)" % rel(figs["stability_order"]), ""]
    uw = data.get("unwrap") or []
    if uw:
        L += ["## Multi-frequency phase unwrapping (Kinect v2 frequencies)", "",
              "Baseline of the ratio: libfreenect2's scheme on the same noisy phases in the same run.", ""]
        hdr = ["amplitudes", "sigma", "method", "wrap errors", "flagged", "wrong and unflagged", "median |e| (m)", "us/px", "ratio to freenect2"]
        body = [[r["amplitudes"], r["sigma"], r["method"], g(r["wrap_error_rate"]), g(r["flagged_rate"]),
                 g(r["wrong_unflagged_rate"]), g(r["median_abs_error_m"]), g(r["us_per_px"]), g(r["wrap_error_ratio_to_freenect2"])]
                for r in uw]
        L += [md_table(hdr, body), ""]
    if "breakdown" in figs:
        L += ["### Breakdown thresholds per method", "", md_table(*figs["breakdown_table"]), "",
              "`never`: the success rate does not stay >= 0.9 on the grid; `n/a`: experiment not run.", ""]
    L += ["## Experiments", ""] + EXPERIMENTS + ["", "## CSV columns", ""]
    for name, cols in COLUMNS.items():
        L += ["`%s`:" % name, "", md_table(["column", "meaning"], cols), ""]
    L += ["All accuracy columns are deterministic from the seed (identical bytes for any thread count); "
          "columns marked TIMING are measurements.", ""]
    write_atomic(path, "\n".join(L))


def shared_machine_note(kv):
    """Report line(s) for a run's meta key/values: a warning when the load average at the start was
    above 1 on the 2 cores (the end value includes the bench's own threads), else nothing."""
    try:
        load = float(kv.get("loadavg_start", "nan"))
    except ValueError:
        load = float("nan")
    if load <= 1.0:
        return []
    return ["- the machine was shared with other work when the run started (load above 1 on 2 cores): "
            "timing columns are upper bounds."]


def write_atomic(path, text):
    """Writes text to path through a temporary name, so a failed run leaves no half-written report."""
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def report_args(description, results_help):
    """The report scripts' shared command line: CSV_DIR [--fig-dir] [--results] [--commands] [--repo].
    Returns (args, fig_dir, commands_file) with the defaults CSV_DIR/fig and CSV_DIR/commands.txt."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("csv_dir")
    ap.add_argument("--fig-dir")
    ap.add_argument("--results", help=results_help)
    ap.add_argument("--commands", help="text file with the command lines used (default CSV_DIR/commands.txt)")
    ap.add_argument("--repo", default=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    a = ap.parse_args()
    return a, a.fig_dir or os.path.join(a.csv_dir, "fig"), a.commands or os.path.join(a.csv_dir, "commands.txt")


def main():
    a, fig_dir, commands = report_args(__doc__.split("\n")[0], "write the Markdown report here (e.g. docs/results.md)")
    names = ["speed_accuracy", "mse_snr", "stability_separation", "stability_amplitude", "stability_order",
             "stability_separation_breakdown", "stability_amplitude_breakdown", "unwrap", "run_meta"]
    data = {n: read_csv(os.path.join(a.csv_dir, n + ".csv")) for n in names}
    if not any(data.values()):
        sys.exit("plot_bench.py: no benchmark CSVs in %s" % a.csv_dir)
    figs = {}
    if data["speed_accuracy"]:
        figs["speed_accuracy"] = plot_speed_accuracy(data["speed_accuracy"], fig_dir)[0]
    if data["mse_snr"]:
        figs["mse_snr"] = plot_mse_snr(data["mse_snr"], fig_dir)[0]
    if data["stability_separation"]:
        figs["stability_separation"] = heatmaps(data["stability_separation"], "separation_cells", "snr_db",
                                                "Success rate: two equal returns, separation (cells c/2B) x SNR",
                                                "separation (cells)", "SNR (dB)", fig_dir, "stability_separation")[0]
    if data["stability_amplitude"]:
        figs["stability_amplitude"] = heatmaps(data["stability_amplitude"], "amplitude_ratio", "snr_db",
                                               "Success rate: amplitude ratio x SNR (separation one cell)",
                                               "weak / strong amplitude", "SNR (dB)", fig_dir, "stability_amplitude")[0]
    if data["stability_order"]:
        figs["stability_order"] = plot_order(data["stability_order"], fig_dir)[0]
    if data["stability_separation_breakdown"] or data["stability_amplitude_breakdown"]:
        header, table = breakdown_table(data["stability_separation_breakdown"], data["stability_amplitude_breakdown"],
                                        data["stability_order"])
        figs["breakdown"] = plot_breakdown(header, table, fig_dir)[0]
        figs["breakdown_table"] = (header, table)
        print(md_table(header, table))
    for k, v in figs.items():
        if k != "breakdown_table":
            print("wrote", v, "(+ .svg)")
    if a.results:
        write_results(a.results, a.csv_dir, fig_dir, data, figs, commands, a.repo)
        print("wrote", a.results)


if __name__ == "__main__":
    main()
