"""The Mirs-Alioth hybrid model: parameters, morphing, actuation, dynamics, CasADi Functions."""

from .parameters import NAMES, TABLE, Parameters, ParameterError, defaults

__all__ = ["NAMES", "TABLE", "Parameters", "ParameterError", "defaults"]
