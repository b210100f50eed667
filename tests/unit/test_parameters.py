"""Table I and the values derived from it; overrides and their errors."""

import math

import numpy as np
import pytest

from model import functions
from model.parameters import NAMES, PAPER_NAMES, TABLE, ParameterError, Parameters, water_density

P = Parameters()


def test_table_i_values_are_the_papers():
    # a few values typed from Table I of the paper, independently of model/parameters.py
    printed = {"m": 0.7, "m_p": 0.019, "l": 0.125, "d_0": 0.082, "z_bf": 0.0675, "z_bp": 0.0232,
               "z_gf": 0.0550, "z_gp": 0.0264, "z_t": 0.0525, "B": 7.03, "V_p": 9.493e-6, "V_f": 6.650e-4,
               "I_xxf": 0.122, "I_yyf": 0.104, "I_zzf": 0.072, "I_xxp": 2.15e-4, "I_zzp": 2.68e-4,
               "K_0T": 1.0989e-6, "K_0M": 1.5789e-9, "K_1T": 0.7041e-3, "K_1M": 0.9160e-5,
               "X_u": 7.3339, "Y_v": 9.7790, "Z_w": 10.2610, "K_p": 0.0037, "M_q": 0.0040, "N_r": 0.0127,
               "X_udot": -0.5495, "X_qdot": 3.76e-3, "Y_pdot": -4.53e-3, "Y_vdot": -0.6190,
               "Z_wdot": -0.4608, "K_pdot": -0.0043, "M_qdot": -0.0035, "N_rdot": -0.0008}
    for name, value in printed.items():
        assert P[name] == value, name


def test_value_references_are_unique_and_explicit():
    vrs = [p.vr for p in TABLE]
    assert len(set(vrs)) == len(vrs)
    assert len(set(NAMES)) == len(NAMES)


def test_hover_speed_from_table_i():
    """Hover at beta = pi/2: each motor at sqrt(m g / (4 K_0T)) gives zero acceleration."""
    omega = math.sqrt(P["m"] * P["g"] / (4 * P["K_0T"]))
    x = np.zeros(13)
    x[3] = 1.0
    u = np.r_[[omega] * 4, math.pi / 2, np.zeros(6)]
    xdot = np.asarray(functions.get("rhs")(x, u, P.vector(), 0)).ravel()
    assert np.max(np.abs(xdot[7:13])) < 1e-12
    assert omega == pytest.approx(1249.68, abs=0.01)


def test_density_implied_by_buoyancy_is_sea_water():
    """B = rho g (4 V_p + V_f): rho lies in sea water's 1020-1030 kg/m^3 up to the rounding of B.

    B is printed to three digits (7.03 N, +-0.005 N): at standard gravity rho = 1019.8, and the
    interval that B's rounding allows reaches into [1020, 1030]. With g = 9.8 (the authors'
    likely value) rho = 1020.4. This ties B to V_p and V_f.
    """
    rho = water_density(P)
    lo = water_density(P.replace(B=P["B"] - 0.005))
    hi = water_density(P.replace(B=P["B"] + 0.005))
    assert lo < rho < hi
    assert hi >= 1020.0 and lo <= 1030.0
    assert 1015.0 < rho < 1030.0
    assert 1020.0 <= water_density(P.replace(g=9.8)) <= 1030.0


@pytest.mark.parametrize("beta", np.linspace(-math.pi / 2, math.pi / 2, 37))
def test_cog_below_cob_for_every_beta(beta):
    _, _, dz, _, _ = functions.get("morphing")(beta, P.vector())
    assert float(dz) > 0.008


def test_z_delta_is_z_t_and_follows_it():
    assert P["z_delta"] == P["z_t"]
    assert Parameters({"z_t": 0.06})["z_delta"] == 0.06
    assert Parameters({"z_t": 0.06, "z_delta": 0.05})["z_delta"] == 0.05


def test_override_changes_the_vector():
    p = Parameters({"m": 0.75})
    assert p.vector()[NAMES.index("m")] == 0.75
    assert p.replace(B=7.0)["m"] == 0.75


@pytest.mark.parametrize(
    "overrides, message",
    [
        ({"mass": 1.0}, "unknown parameter(s) 'mass'"),
        ({"m": -0.7}, "parameter 'm': expected > 0 but got -0.7"),
        ({"V_f": 0.0}, "parameter 'V_f': expected > 0 but got 0.0"),
        ({"m": float("nan")}, "parameter 'm': expected a finite number but got nan"),
        ({"K_0T": float("inf")}, "parameter 'K_0T': expected a finite number"),
        ({"Z_wdot": 0.3}, "parameter 'Z_wdot': expected <= 0"),
        ({"m": "heavy"}, "parameter 'm': expected a number but got 'heavy'"),
        ({"m_p": 0.2}, "four units"),
    ],
)
def test_bad_overrides_name_the_problem(overrides, message):
    with pytest.raises(ParameterError) as err:
        Parameters(overrides)
    assert message in str(err.value)
    assert isinstance(err.value, ValueError)


def test_effect_parameters_default_off():
    assert len(PAPER_NAMES) == 39
    for row in TABLE:
        if row.source.startswith("effect:") and row.name not in ("w_surf",):
            assert row.value == 0.0, row.name
