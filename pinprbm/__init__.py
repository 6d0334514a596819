"""pinprbm: passive exoskeletons with flexible spring elements on a human body.

Pseudo-rigid-body models (PRBM) of spring elements, their static equilibrium on Pinocchio
models by SQP steps solved with proxsuite, and the joint loads of a person wearing them.
"""

__version__ = "0.1.0"

from .errors import InvalidInputError, NotConvergedError, NotFoundError, PinprbmError

__all__ = [
    "InvalidInputError",
    "NotConvergedError",
    "NotFoundError",
    "PinprbmError",
    "__version__",
]
