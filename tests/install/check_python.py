"""Run by tests/install/run_consumer.cmake with PYTHONPATH = the installed prefix only: the
installed module imports and solves one noise-free pixel (one return at 2 m, four frequencies;
M(f) = exp(-j 4 pi f r / c), docs/conventions.md)."""
import numpy as np

import tof

assert "dist-packages" in tof.__file__, tof.__file__
f = np.arange(1, 5) * 1e7
m = tof.Measurement.phasor(np.exp(-4j * np.pi * f * 2.0 / 299792458.0).reshape(1, 1, 4), f)
s = tof.solve(m, method="four-bucket")
assert abs(s.ranges[0, 0, 0] - 2.0) < 1e-4, s.ranges
print("python: imported %s, solved %.6f m" % (tof.__file__, s.ranges[0, 0, 0]))
