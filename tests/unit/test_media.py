"""Medium switching (15) with hysteresis."""

import numpy as np
import pytest

from model import functions, printed
from model.parameters import Parameters

P = Parameters()
PV = P.vector()
ZD, ZH = P["z_delta"], P["z_hyst"]


def nxt(medium, z, p=PV):
    return int(float(functions.get("next_medium")(medium, z, p)))


@pytest.mark.parametrize(
    "medium, z, expected",
    [
        (0, -0.001, 0), (0, 0.0, 1), (0, ZD, 2), (0, 1.0, 2),  # going down: at the boundary
        (1, -ZH / 2, 1), (1, -ZH - 1e-9, 0), (1, ZD - 1e-9, 1), (1, ZD, 2),
        (2, ZD - ZH / 2, 2), (2, ZD - ZH - 1e-9, 1), (2, -ZH - 1e-9, 0), (2, 0.0, 1),
    ],
)
def test_next_medium_with_hysteresis(medium, z, expected):
    assert nxt(medium, z) == expected


def test_zero_hysteresis_is_the_memoryless_15():
    p0 = P.replace(z_hyst=0.0).vector()
    for z in np.linspace(-0.1, 0.2, 61):
        memoryless = int(z >= 0) + int(z >= ZD)
        for m in (0, 1, 2):
            assert nxt(m, z, p0) == memoryless


def test_printed_15_overlaps_where_the_derived_one_does_not():
    """Erratum E8: (15a) z >= 0 and (15b) z_delta > z >= 0 both claim z = z_delta / 2."""
    assert printed.medium_printed(ZD / 2, ZD) == {"aquatic", "aquatic (B_0)"}
    assert printed.medium_printed(-0.1, ZD) == {"aerial"}
    assert nxt(0, ZD / 2) == 1  # one medium: transition


def test_event_indicators_are_continuous_scaled_residuals():
    f = functions.get("event_indicators")
    x = np.zeros(13)
    x[3] = 1
    vals = []
    for z in np.linspace(-0.05, 0.1, 31):
        x[2] = z
        vals.append(np.asarray(f(x, PV)).ravel())
    vals = np.array(vals)
    steps = np.abs(np.diff(vals, axis=0)).max()
    assert steps == pytest.approx(0.005 / ZD, rel=1e-9)  # linear in z: no jumps
    x[2] = ZD
    assert np.asarray(f(x, PV)).ravel()[1] == 0.0
