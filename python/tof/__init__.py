"""tof: time-of-flight simulation and inverse solvers from Python (docs/python.md).

The functions call the code behind the ``tof`` command line, so Python and the CLI give the
same bytes for the same options:

    render(scene, rig=None, out=None, **options) -> Capture   # ``tof render``
    load(folder) -> Capture                                  # a ``tof render`` folder
    Measurement.phasor(values, frequencies_hz, ...)          # your own arrays (real cameras)
    solve(capture_or_measurement, method, K, ...) -> Solution  # the solvers' front door
    eval(solution, capture) -> EvalReport                    # ``tof eval`` (every true layer)
    Dataset(folder)                                          # a ``tof dataset`` folder, for DataLoaders
    methods() -> list of method names

Arrays are numpy arrays: a loaded folder's are memory-mapped (no copy), a solution's own the
C++ buffers (no copy). Errors are Python exceptions carrying the CLI's messages, which name the
file, the JSON pointer or the option at fault (ValueError for bad input, RuntimeError for
failures while running).
"""

import json
import os
import tempfile

import numpy as np

from . import _core

__all__ = ["Capture", "Measurement", "Solution", "EvalReport", "Dataset", "render", "load", "solve", "eval",
           "methods"]


def methods():
    """The solver method names, in ``tof solve --method``'s order."""
    return list(_core.methods())


class Measurement:
    """What the solvers take (docs/formats.md, "Measurements"): ``values`` (H, W, S) and the model.

    kind "phasor": complex ``values`` M(f) at ``frequencies_hz``; "correlation": real samples
    y_n of a code with ``period_s``, ``sample_period_s`` and ``phi_hat`` (m = -Omega..Omega);
    "time-series": real samples at ``t0_s + i dt_s`` with a Gaussian PSF of std ``psf_sigma_s``.
    ``noise_sigma`` (scalar, < 0 unknown) or ``noise_sigma_map`` (H, W), ``invalid`` (H, W)
    pixels to skip, ``range_gt`` (H, W) ground truth when known. Units are SI.
    """

    _FIELDS = dict(kind="phasor", source="python", values=None, frequencies_hz=(), period_s=0.0,
                   sample_period_s=0.0, phi_hat=(), offset=True, t0_s=0.0, dt_s=0.0, psf_sigma_s=0.0,
                   noise_sigma=-1.0, noise_sigma_map=None, invalid=None, range_gt=None, units="")

    def __init__(self, **fields):
        unknown = set(fields) - set(self._FIELDS)
        if unknown:
            raise ValueError("tof.Measurement: unknown field(s) %s (known: %s)" %
                             (", ".join(sorted(unknown)), ", ".join(self._FIELDS)))
        for k, v in self._FIELDS.items():
            setattr(self, k, fields.get(k, v))
        if self.values is None:
            raise ValueError("tof.Measurement: values (H, W, S) are required")

    @classmethod
    def phasor(cls, values, frequencies_hz, noise_sigma=-1.0, **fields):
        """Complex (H, W, F) phasors M(f) = sum_k a_k exp(-j 4 pi f r_k / c) at frequencies_hz."""
        return cls(kind="phasor", values=np.asarray(values, np.complex64), frequencies_hz=list(frequencies_hz),
                   noise_sigma=noise_sigma, **fields)

    @classmethod
    def correlation(cls, values, period_s, sample_period_s, phi_hat, noise_sigma=-1.0, **fields):
        """Real (H, W, N) coded-ToF samples y_n = sum_k beta_k phi(n Ts - tau_k) + D."""
        return cls(kind="correlation", values=np.asarray(values, np.float32), period_s=period_s,
                   sample_period_s=sample_period_s, phi_hat=list(phi_hat), noise_sigma=noise_sigma, **fields)

    @classmethod
    def time_series(cls, values, t0_s, dt_s, psf_sigma_s, noise_sigma=-1.0, **fields):
        """Real (H, W, T) time-resolved samples at t0_s + i dt_s, Gaussian PSF of std psf_sigma_s."""
        return cls(kind="time-series", values=np.asarray(values, np.float32), t0_s=t0_s, dt_s=dt_s,
                   psf_sigma_s=psf_sigma_s, noise_sigma=noise_sigma, **fields)

    def _dict(self):
        return {k: getattr(self, k) for k in self._FIELDS}

    @property
    def shape(self):
        return tuple(np.shape(self.values))

    def __repr__(self):
        return "tof.Measurement(kind=%r, shape=%r, source=%r)" % (self.kind, self.shape, self.source)


class _Arrays(dict):
    """The arrays of a folder by name (``phasors``, ``frames``, ``range_gt`` ...), memory-mapped on first use."""

    def __init__(self, folder, names):
        super().__init__()
        self._folder, self._names = folder, list(names)

    def __missing__(self, name):
        file = name if name.endswith(".npy") else name + ".npy"
        if file not in self._names:
            raise KeyError("%s: no array %r (have: %s)" % (self._folder, name,
                                                           ", ".join(n[:-4] for n in self._names)))
        value = np.load(os.path.join(self._folder, file), mmap_mode="r")
        self[name] = value
        return value

    def keys(self):
        return [n[:-4] for n in self._names]

    def __iter__(self):
        return iter(self.keys())

    def __len__(self):
        return len(self._names)

    def __contains__(self, name):
        return (name if name.endswith(".npy") else name + ".npy") in self._names


class Capture:
    """A ``tof render`` folder: ``meta`` (meta.json as a dict), ``arrays`` (numpy, memory-mapped),
    ``measurement`` (what ``tof solve`` reads from it) and ``folder``.

    ``capture["phasors"]`` is ``capture.arrays["phasors"]``; ``capture.transient()`` gives the
    dense (C, H, W, T) histogram from either stored format.
    """

    def __init__(self, folder, _keep=None):
        self.folder = os.path.abspath(folder)
        meta_path = os.path.join(self.folder, "meta.json")
        if not os.path.isfile(meta_path):
            raise FileNotFoundError("%s: no meta.json (not a finished tof render folder)" % self.folder)
        with open(meta_path) as f:
            self.meta = json.load(f)
        self.arrays = _Arrays(self.folder, self.meta.get("arrays", {}).keys())
        self._keep = _keep  # a temporary folder this capture owns
        self._measurement = None

    def __getitem__(self, name):
        return self.arrays[name]

    @property
    def measurement(self):
        if self._measurement is None:
            self._measurement = Measurement(**_core.read_measurement(self.folder))
        return self._measurement

    @property
    def channels(self):
        return list(self.meta.get("channels", []))

    def transient(self):
        """The dense (C, H, W, T) time histogram (transient.npy, or expanded from the sparse rows)."""
        if "transient" in self.arrays:
            return np.asarray(self.arrays["transient"])
        if "transient_values" not in self.arrays:
            raise KeyError("%s: no transient (render with transient=True)" % self.folder)
        off, bins, vals = (np.asarray(self.arrays["transient_" + n]) for n in ("offsets", "bins", "values"))
        H, W, C, T = self.meta["height"], self.meta["width"], vals.shape[1], self.meta["transient"]["bins"]
        dense = np.zeros((C, H * W, T), np.float32)
        rows = np.repeat(np.arange(H * W), np.diff(off.astype(np.int64)))
        dense[:, rows, bins] = vals.T
        return dense.reshape(C, H, W, T)

    def __repr__(self):
        return "tof.Capture(%r, %dx%d, arrays: %s)" % (self.folder, self.meta.get("width", 0),
                                                       self.meta.get("height", 0), ", ".join(self.arrays.keys()))


def load(folder):
    """The ``tof render`` folder ``folder`` as a Capture (arrays memory-mapped, nothing copied)."""
    return Capture(folder)


def render(scene, rig=None, out=None, **options):
    """Render ``scene`` (glTF) for ``rig`` (a rig JSON path) as ``tof render`` does; returns a Capture.

    ``options`` are ``tof render``'s options with '_' for '-': width, height, spp, seed, threads,
    sampler ("sobol" | "independent"), frequencies (Hz), phase_steps, max_bounces, transient
    (bool), transient_format ("dense" | "sparse" | "both"), t_start, bin_width (strings with
    units, e.g. "10ps"), bins, camera_position, camera_target, yfov (degrees), baseline, exr
    (bool, default False). ``out``: the output folder (replaced if it is a finished render);
    None renders into a temporary folder that lives as long as the Capture.
    """
    opts = dict(options)
    if rig is not None:
        opts["rig"] = os.fspath(rig)
    keep = None
    if out is None:
        keep = tempfile.TemporaryDirectory(prefix="tof-render-")
        out = os.path.join(keep.name, "capture")
    _core.render(os.fspath(scene), os.fspath(out), opts)
    return Capture(out, _keep=keep)


class Solution:
    """Per-pixel returns of a solve: ``ranges`` (H, W, K_max, m, sorted, 0 beyond ``k``),
    ``amplitudes`` (complex), ``k`` (returns found), ``status`` and ``reasons`` (per pixel),
    ``return_status`` (per return flags), ``residual``, ``condition``, ``extras`` (method-specific
    arrays such as lifetime) and, when written, ``folder`` (a ``tof solve`` output folder).
    """

    def __init__(self, d, folder=None, summary="", _keep=None):
        self.__dict__.update(d)
        self.folder, self.summary, self._keep = folder, summary, _keep

    def __repr__(self):
        return "tof.Solution(method=%r, shape=%r, folder=%r)" % (self.method, self.ranges.shape, self.folder)


def _solve_options(method, K, options):
    opts = dict(options)
    opts["method"] = method
    opts["K"] = str(K)
    return opts


def solve(data, method="mpencil", K=1, out=None, **options):
    """Solve every pixel of ``data`` (a Capture or a Measurement) with ``method`` (see methods()).

    ``K``: returns per pixel or "auto". ``options`` are ``tof solve``'s with '_' for '-': subspace,
    criterion, K_max, sigma, lambda_, oversampling, range_min, range_max, max_iterations, rho,
    tau_min, tau_max, unwrap, no_subsurface, threads, code. A Capture is solved as ``tof solve
    FOLDER --out OUT`` (``out`` None: a temporary folder owned by the Solution), so ``eval`` can
    score it; a Measurement is solved in memory (``out`` must be None). Refused options or an
    unusable measurement raise ValueError with the CLI's message.
    """
    opts = _solve_options(method, K, options)
    if isinstance(data, Capture):
        keep = None
        if out is None:
            keep = tempfile.TemporaryDirectory(prefix="tof-solve-")
            out = os.path.join(keep.name, "solve")
        summary = _core.solve_job(data.folder, os.fspath(out), opts)
        sol = Solution(_core.solve(data.measurement._dict(), opts), folder=os.path.abspath(out), summary=summary,
                       _keep=keep)
        return sol
    if not isinstance(data, Measurement):
        raise TypeError("tof.solve: expected a tof.Capture or tof.Measurement, got %s" % type(data).__name__)
    if out is not None:
        raise ValueError("tof.solve: out is for a Capture (a render folder); write a Measurement's solution yourself")
    return Solution(_core.solve(data._dict(), opts))


class EvalReport:
    """``tof eval``'s report: ``table`` (the text it prints) and ``json`` (eval.json as a dict;
    ``json["layers"]`` scores every true layer, by assignment)."""

    def __init__(self, table, folder):
        self.table = table
        with open(os.path.join(folder, "eval.json")) as f:
            self.json = json.load(f)

    @property
    def layers(self):
        return self.json.get("layers", [])

    def __repr__(self):
        return self.table


def eval(solution, capture, sigma=None, tolerance=None, merge=True):  # noqa: A001 (the CLI's name)
    """Score ``solution`` against ``capture``'s ground truth as ``tof eval EST TRUTH`` does.

    Needs a written solution (``solve`` of a Capture) and a render folder; writes eval.json,
    eval.csv and the layer arrays into the solution's folder. ``tolerance``: the found test's
    floor in metres (default 0.02); ``merge``: score layers the measurement cannot tell apart as one.
    """
    if getattr(solution, "folder", None) is None:
        raise ValueError("tof.eval: the solution has no folder; solve a tof.Capture (tof.solve(capture, ...))")
    tol = _core.default_tolerance_m if tolerance is None else float(tolerance)
    table = _core.evaluate(solution.folder, capture.folder, sigma, tol, bool(merge))
    return EvalReport(table, solution.folder)


class Dataset:
    """A ``tof dataset`` folder: ``len(ds)`` items, ``ds[i]`` the dict of item i's arrays (numpy,
    memory-mapped) plus ``"meta"`` (its index line), iteration in index order. It follows the
    ``__len__`` / ``__getitem__`` protocol, so ``torch.utils.data.DataLoader(ds)`` takes it.

    ``arrays`` restricts what an item returns (names without ``.npy``, e.g. ["frames", "depth_gt"]).
    """

    def __init__(self, folder, arrays=None):
        self.folder = os.path.abspath(folder)
        index = os.path.join(self.folder, "index.jsonl")
        if not os.path.isfile(index):
            raise FileNotFoundError("%s: no index.jsonl (not a tof dataset folder, or its run has not finished)" %
                                    self.folder)
        with open(index) as f:
            self.index = [json.loads(line) for line in f if line.strip()]
        self.index.sort(key=lambda e: e["index"])
        self.arrays = None if arrays is None else list(arrays)

    def __len__(self):
        return len(self.index)

    def __getitem__(self, i):
        if not isinstance(i, (int, np.integer)):
            raise TypeError("tof.Dataset: index must be an integer, got %s" % type(i).__name__)
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError("tof.Dataset: index %d outside [0, %d)" % (i, len(self)))
        entry = self.index[i]
        item = os.path.join(self.folder, entry["name"])
        names = [n[:-4] for n in entry["files"]] if self.arrays is None else self.arrays
        out = {}
        for n in names:
            path = os.path.join(item, n + ".npy")
            if not os.path.isfile(path):
                raise KeyError("%s: item %d has no array %r" % (item, i, n))
            out[n] = np.load(path, mmap_mode="r")
        out["meta"] = entry
        return out

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    def __repr__(self):
        return "tof.Dataset(%r, %d items)" % (self.folder, len(self))
