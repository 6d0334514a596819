"""pinprbm: passive exoskeletons with flexible spring elements on a human body.

Pseudo-rigid-body models (PRBM) of spring elements, their static equilibrium on Pinocchio
models by SQP steps solved with proxsuite, and the joint loads of a person wearing them.
"""

__version__ = "0.1.0"

from .errors import InvalidInputError, NotConvergedError, NotFoundError, PinprbmError
from .human import HumanModel, load_human, neutral_configuration
from .inverse_dynamics import ExternalWrench
from .lift import ExoFrameResult, Exoskeleton, LiftOptions, LiftResult, run_lift
from .subject import Subject, SubjectOptions, build_subject
from .trial import Trial, load_trial

__all__ = [
    "ExoFrameResult",
    "Exoskeleton",
    "ExternalWrench",
    "HumanModel",
    "InvalidInputError",
    "LiftOptions",
    "LiftResult",
    "NotConvergedError",
    "NotFoundError",
    "PinprbmError",
    "Subject",
    "SubjectOptions",
    "Trial",
    "build_subject",
    "load_human",
    "load_trial",
    "neutral_configuration",
    "run_lift",
    "__version__",
]
