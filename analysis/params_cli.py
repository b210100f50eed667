"""Shared command-line options: parameter overrides and tilt-angle checks."""

from __future__ import annotations

import math

from model.parameters import LIMITS, Parameters

__all__ = ["add_param_option", "parameters_from", "check_beta"]


def add_param_option(parser) -> None:
    """Add ``--param NAME=VALUE`` (repeatable) to a parser."""
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a model parameter (repeatable), e.g. --param m=0.75",
    )


def parameters_from(args) -> Parameters:
    """The :class:`Parameters` of ``--param`` overrides; errors name the bad item."""
    overrides = {}
    for item in args.param:
        name, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--param expects NAME=VALUE but got {item!r}")
        overrides[name.strip()] = value.strip()
    return Parameters(overrides)


def check_beta(beta: float, name: str = "beta") -> float:
    """Return ``beta`` if finite and within [-pi/2, pi/2] (a 1e-12 rad tolerance), else raise."""
    beta = float(beta)
    lo, hi = LIMITS["beta_min"], LIMITS["beta_max"]
    if not math.isfinite(beta) or not (lo - 1e-12 <= beta <= hi + 1e-12):
        raise ValueError(f"{name} must be a finite angle in [-pi/2, pi/2] rad but was {beta}")
    return min(max(beta, lo), hi)
