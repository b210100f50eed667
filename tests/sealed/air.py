"""``air_drag``: the aerodynamic drag the paper neglects in air (its Section III-C)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .vehicle import SHAPE

__all__ = ["AirDrag"]


@dataclass(frozen=True)
class AirDrag:
    """Parasitic drag of the airframe and the rotors' drag (blade flapping and induced drag).

    Parasitic: a bluff body, ``F_j = -1/2 rho_air C_D A_j |V| V_j`` with the side and top areas
    of :data:`vehicle.SHAPE` and ``C_D = 1.0`` (side) and ``1.2`` (top) (Hoerner 1965,
    *Fluid-Dynamic Drag*), acting at ``z_cp`` above the CoB (the units and propeller discs raise
    the centre of pressure); only on the dry share ``1 - ctx.fh`` of the hull.

    Rotors: a rotor moving edgewise through the air tilts its disc back (blade flapping) and
    its blades' profile and induced drag add up to an H-force opposite to the in-plane velocity
    of its hub, proportional to the rotor speed: ``f_i = -lambda |Omega_i| (v_i - (t_i . v_i) t_i)``
    at the hub (Martin and Salaun 2010, *The true role of accelerometer feedback in quadrotor
    control*, ICRA; Leishman 2006, *Principles of Helicopter Aerodynamics*, ch. 4 and 6;
    Mahony, Kumar and Corke 2012, IEEE RAM). ``lambda = 5.6e-5 N s^2/m`` gives the whole vehicle
    ``4 lambda Omega_h = 0.28 N s/m`` at hover (``Omega_h = 1250 rad/s``), the lumped rotor-drag
    coefficient measured on quadrotors of this size. Only on the dry share of each propeller.
    """

    c_side: float = 1.0
    c_top: float = 1.2
    z_cp: float = 0.02
    rotor: float = 5.6e-5

    def wrench(self, ctx) -> list[float]:
        out = [0.0] * 6
        u, v, w = ctx.v
        p_, q_, r_ = ctx.om
        dry = 1.0 - ctx.fh
        if dry > 0.0:
            k = -0.5 * SHAPE.rho_air * dry
            # velocity of the centre of pressure (0, 0, -z_cp)
            zc = -self.z_cp
            vx, vy, vz = u + q_ * zc, v - p_ * zc, w
            sp = math.sqrt(vx * vx + vy * vy + vz * vz)
            F = (k * self.c_side * SHAPE.frontal_area * sp * vx, k * self.c_side * SHAPE.frontal_area * sp * vy,
                 k * self.c_top * SHAPE.top_area * sp * vz)
            out[0], out[1], out[2] = F
            out[3] += -zc * F[1]
            out[4] += zc * F[0]
        for i in range(4):
            d = 1.0 - ctx.wet[i]
            if d <= 0.0:
                continue
            rx, ry, rz = ctx.hubs[i]
            tx, ty, tz = ctx.axes[i]
            hx, hy, hz = u + q_ * rz - r_ * ry, v + r_ * rx - p_ * rz, w + p_ * ry - q_ * rx
            a = hx * tx + hy * ty + hz * tz
            k = -self.rotor * d * abs(ctx.Omega[i])
            fx, fy, fz = k * (hx - a * tx), k * (hy - a * ty), k * (hz - a * tz)
            out[0] += fx
            out[1] += fy
            out[2] += fz
            out[3] += ry * fz - rz * fy
            out[4] += rz * fx - rx * fz
            out[5] += rx * fy - ry * fx
        return out
