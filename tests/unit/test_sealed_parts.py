"""The sealed world's parts do what their docstrings say (``tests/sealed``): geometry,
switching laws, wetting, propeller factors, actuators, excitation.

Expected values come from closed forms worked out by hand (a sphere's cap, a disc's segment,
the DC motor's time constant...), not from the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.sealed import rigid
from tests.sealed.actuators import Motors, Servo
from tests.sealed.excitation import Excitation, manoeuvre_train, sequences
from tests.sealed.propellers import surface_proximity
from tests.sealed.surface import ClingBand, DiscImmersion, ShallowSwitch, next_medium, segment_fraction
from tests.sealed.vehicle import SHAPE, TABLE_I, table, water_density
from tests.sealed.water import cap_fraction

BETAS = (-math.pi / 2, -0.7, 0.0, 0.4, math.pi / 2)


@pytest.mark.parametrize("beta", BETAS)
def test_closed_form_inertia_equals_the_rigid_sum_and_the_cob_is_the_centroid(beta):
    p = dict(TABLE_I)
    dz, Ixx, Iyy, Izz = rigid.mass_properties(p, beta)
    I = rigid.inertia_tensor(p, beta)
    assert (Ixx, Iyy, Izz) == pytest.approx(tuple(np.diag(I)), rel=1e-14)
    assert np.abs(I - np.diag(np.diag(I))).max() < 1e-15
    # the volume-weighted centroid of the hull and the units is the origin
    first = p["V_f"] * np.array(rigid.hull_centroid(p, beta))
    for r in rigid.unit_centroids(p, beta):
        first += p["V_p"] * np.array(r)
    assert np.abs(first).max() < 1e-18
    for t in rigid.thrust_axes(beta):
        assert math.hypot(*t) == pytest.approx(1.0, abs=1e-15)


def test_table_rejects_unknown_names_and_non_finite_values():
    with pytest.raises(KeyError, match="unknown Table I parameter 'mass'"):
        table(mass=1.0)
    with pytest.raises(ValueError, match="not finite"):
        table(m=float("nan"))
    assert water_density(TABLE_I) == pytest.approx(1019.8, abs=0.1)
    a, b, c = SHAPE.hull_axes
    assert 4 / 3 * math.pi * a * b * c == pytest.approx(TABLE_I["V_f"], rel=2e-3)


def test_project_medium_memory_has_its_band():
    zd, zh = TABLE_I["z_delta"], TABLE_I["z_hyst"]
    seq, m = [], None
    for z in (-0.1, 0.0, zd - 1e-4, zd, zd - 0.005, zd - zh - 1e-4, -0.005, -zh - 1e-4):
        m = next_medium(m, z, zd, zh)
        seq.append(m)
    assert seq == [0, 1, 1, 2, 2, 1, 1, 0]


def test_segment_fraction_is_a_disc_segment():
    assert segment_fraction(0.0) == pytest.approx(0.5)
    assert segment_fraction(-1.0) == 0.0 and segment_fraction(1.0) == 1.0
    for x in (0.1, 0.5, 0.9):
        assert segment_fraction(x) + segment_fraction(-x) == pytest.approx(1.0)
    # the segment beyond a chord half a radius from the centre is 1/3 - sqrt(3)/(4 pi) of the disc
    assert segment_fraction(-0.5) == pytest.approx(1 / 3 - math.sqrt(3) / (4 * math.pi))


def test_disc_immersion_switches_a_level_disc_at_once_and_blends_a_tilted_one():
    law = DiscImmersion()
    up = rigid.thrust_axes(math.pi / 2)
    n = (0.0, 0.0, 1.0)
    assert law.wetness(0, None, [-1e-4, 1e-4, 0.0, 0.02], up, n) == [0.0, 1.0, 1.0, 1.0]
    tilted = rigid.thrust_axes(-math.pi / 3)  # thrust axes 30 degrees from the vertical
    half = law.prop_radius * 0.5
    w = law.wetness(0, None, [0.0, half, -half, 0.5 * half], tilted, n)
    assert w[:3] == pytest.approx([0.5, 1.0, 0.0])
    assert w[3] == pytest.approx(segment_fraction(0.5))


def test_cling_band_and_shallow_switch():
    band = ClingBand()
    f = band.update((0, 0, 0, 0), [0.0, band.enter, -0.1, 0.007])
    assert f == (0, 1, 0, 0)
    assert band.update((1, 1, 1, 1), [0.0, -0.019, -band.leave, 0.05]) == (1, 1, 0, 1)
    sw = ShallowSwitch()
    assert sw.update(None, None, sw.depth) == (1, 1, 1, 1)
    assert sw.update((1, 1, 1, 1), None, sw.depth - 1e-6) == (0, 0, 0, 0)  # no band


def test_cap_fraction_is_a_spherical_cap():
    f, dfdx, dist = cap_fraction(0.0)
    assert (f, dist) == pytest.approx((0.5, 3 / 8))
    assert cap_fraction(-1.0)[0] == 0.0 and cap_fraction(1.0)[0] == 1.0
    for x in (-0.6, 0.2, 0.7):
        h = 1e-6
        num = (cap_fraction(x + h)[0] - cap_fraction(x - h)[0]) / (2 * h)
        assert cap_fraction(x)[1] == pytest.approx(num, rel=1e-6)
        # the cap's centroid by integrating slices pi (1 - s^2) ds from -x to 1
        s = np.linspace(-x, 1.0, 20001)
        area = np.pi * (1 - s**2)
        centroid = np.trapezoid(area * s, s) / np.trapezoid(area, s)
        assert cap_fraction(x)[2] == pytest.approx(centroid, rel=1e-6)
        assert cap_fraction(x)[0] == pytest.approx(np.trapezoid(area, s) / (4 / 3 * np.pi), rel=1e-6)


def test_surface_proximity_is_the_free_surface_image():
    # the image of a pressure-release surface: no loss deep down, 1/17 of the thrust at one radius
    assert surface_proximity(1.0) == pytest.approx(16 / 17)
    assert surface_proximity(20.0) == pytest.approx(1.0, abs=2e-4)
    assert surface_proximity(0.0) == surface_proximity(0.5) == pytest.approx(0.8)
    xs = np.linspace(0.0, 5.0, 60)
    assert np.all(np.diff([surface_proximity(x) for x in xs]) >= 0)


class _Ctx:
    def __init__(self, omega, wet):
        self.Omega, self.wet = omega, wet


def test_motor_time_constant_is_that_of_the_dc_machine():
    mot = Motors()
    ke = 60 / (2 * math.pi * 2300)
    assert mot.k_e == pytest.approx(ke)
    # linearised about hover in air: J Omega'' = -(k^2/R + 2 K_0M Omega) dOmega
    om = 1250.0
    KM = TABLE_I["K_0M"]
    d = 1.0
    acc = mot.accelerations(_Ctx([om - d] * 4, [0.0] * 4), [om] * 4, [KM * (om - d) ** 2] * 4, KM)[0]
    tau = d / acc
    assert tau == pytest.approx(mot.inertia / (ke * ke / mot.resistance + 2 * KM * om), rel=2e-3)
    assert 0.03 < tau < 0.04
    # the current limit caps the torque in water
    acc = mot.accelerations(_Ctx([0.0] * 4, [1.0] * 4), [150.0] * 4, [0.0] * 4, TABLE_I["K_1M"])[0]
    assert acc == pytest.approx(ke * mot.current_max / (mot.inertia + mot.inertia_water))


def test_servo_is_second_order_and_rate_limited():
    sv = Servo()
    # small error: beta'' = (K e - beta') / tau
    assert sv.acceleration(0.0, 0.0, 0.01, 0.0) == pytest.approx(sv.gain * 0.01 / sv.tau)
    # large error: the speed demand saturates, slower when wet
    assert sv.acceleration(0.0, 0.0, 1.0, 0.0) == pytest.approx(sv.rate_dry / sv.tau)
    assert sv.acceleration(0.0, 0.0, 1.0, 1.0) == pytest.approx(sv.rate_wet / sv.tau)
    wn = math.sqrt(sv.gain / sv.tau)
    assert wn == pytest.approx(20.0) and 1 / (2 * sv.tau * wn) == pytest.approx(0.833, abs=1e-3)


def test_manoeuvres_are_3_2_1_1_trains_reproducible_from_the_seed():
    t = np.arange(0, 30, 0.001)
    a = manoeuvre_train(t, np.random.default_rng(5), (0.1, 0.1), (1.0, 1.0))
    b = manoeuvre_train(t, np.random.default_rng(5), (0.1, 0.1), (1.0, 1.0))
    assert np.array_equal(a, b)
    assert set(np.unique(a)) <= {-1.0, 0.0, 1.0}
    # run lengths of the first manoeuvre: 3, 2, 1, 1 units of 0.1 s
    start = np.argmax(a != 0)
    runs, k = [], start
    for _ in range(4):
        v, j = a[k], k
        while a[j] == v:
            j += 1
        runs.append((j - k) * 0.001)
        k = j
    assert runs == pytest.approx([0.3, 0.2, 0.1, 0.1], abs=0.0015)
    assert a[k] == 0.0
    axes, tilt = sequences(Excitation(), t[:20000], np.random.default_rng(1))
    assert axes.shape == (20000, 4) and np.abs(axes).max() == 1.0 and np.abs(tilt).max() == 1.0
    quiet = sequences(Excitation(enabled=False), t[:100], np.random.default_rng(1))
    assert not quiet[0].any() and not quiet[1].any()
