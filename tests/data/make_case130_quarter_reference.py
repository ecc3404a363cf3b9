"""Writes case130_quarter_3d_n<n>.csv, a 3D quarter-domain reference of the axisymmetric
tests: Case130 in their tank (tests/test_sph_axisymmetric.py: _case130_series) at dp =
0.88/n (n cells per float radius), with the 3D Settings that match the axisymmetric
presets (wectool.validation.rz_stiffness.quarter_settings), for 4.05 s. Stored: n = 12
(0.0733 m, 250,040 particles) and n = 11 (0.08 m, 194,688 particles); each takes hours of
CPU time.

    python tests/data/make_case130_quarter_reference.py [n] [duration]
"""

import sys
from pathlib import Path

import numpy as np

from wectool.validation import rz_stiffness

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from test_sph_axisymmetric import _case130_series, _preset_settings, _quarter_reference  # noqa: E402

COLUMNS = "t [s], heave [m], heave velocity [m/s], heave force [N], eta at r = 1.5 m [m], eta at r = 2 m [m]"


def write(n: int, settings, rows, rest: float, weight: float) -> None:
    """rows (columns of COLUMNS) of a run with ``settings`` at dp 0.88/n; rest, weight: the
    fluid's load on the float at rest and its weight [N]."""
    header = (f"Case130, 3D quarter domain, dp {settings.dp:.6g} m, h/dp {settings.h / settings.dp:.3g}, "
              f"the axisymmetric presets' shifting and free-slip walls; load at rest {rest:.0f} N on a "
              f"{weight:.0f} N float; tests/data/make_case130_quarter_reference.py\n{COLUMNS}")
    np.savetxt(_quarter_reference(n), rows.T, fmt="%.7g", delimiter=",", header=header)


def main(n: int = 12, duration: float = 4.05) -> None:
    settings = rz_stiffness.quarter_settings(_preset_settings(0.88 / n))
    rows, (rest, weight) = _case130_series(settings, duration)
    write(n, settings, rows, rest, weight)


if __name__ == "__main__":
    main(*(int(a) if i == 0 else float(a) for i, a in enumerate(sys.argv[1:])))
