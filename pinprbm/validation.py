"""Checks of scalar inputs, with messages that name the quantity and its unit."""

from __future__ import annotations

import math

import numpy as np

from .errors import InvalidInputError


def positive(name: str, value: float, unit: str) -> float:
    """Return `value` as a float if finite and > 0, else raise naming `name` [`unit`]."""
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise InvalidInputError(f"{name} must be a positive finite number [{unit}], got {value}")
    return value


def positive_integer(name: str, value) -> int:
    """Return `value` as an int if it is a whole number >= 1 (not a bool), else raise."""
    whole = isinstance(value, int | np.integer) and not isinstance(value, bool)
    if not (whole or (isinstance(value, float) and value.is_integer())) or value < 1:
        raise InvalidInputError(f"{name} must be a positive integer, got {value}")
    return int(value)
