"""pinprbm: passive exoskeletons with flexible spring elements on a human body.

Pseudo-rigid-body models (PRBM) of spring elements, their static equilibrium on Pinocchio
models by SQP steps solved with proxsuite, and the joint loads of a person wearing them.
The viewer (:mod:`pinprbm.viewer`) and sweeps (:mod:`pinprbm.sweep`) are imported on demand.
"""

__version__ = "0.1.0"

from .assembly import Assembly, ExoskeletonOptions
from .beam import BeamProperties, Prbm, add_prbm, cantilever
from .calibration import calibrate_bending
from .cantilever import Cantilever, CantileverResult
from .constraint_force import solve_constraint_force
from .constraints import (
    FrameAngle,
    LinearConstraint,
    PointOnTarget,
    PointsTogether,
    StringConstraint,
)
from .equilibrium import Equilibrium, EquilibriumProblem, SolverOptions, solve_equilibrium
from .errors import InvalidInputError, NotConvergedError, NotFoundError, PinprbmError
from .exo_equilibrium import ExoEquilibrium, ExoskeletonSolver
from .exo_trial import TrialExoskeleton
from .human import HumanModel, load_human, neutral_configuration
from .inverse import TipLoad, solve_tip_load
from .inverse_dynamics import ExternalWrench
from .kinematics import Point
from .lift import ExoFrameResult, Exoskeleton, LiftOptions, LiftResult, run_lift
from .postures import posture
from .potential import Bushing, DeadLoad
from .springs import SpringJoint
from .subject import Subject, SubjectOptions, build_subject
from .threads import single_blas_thread
from .trial import Trial, load_trial

__all__ = [
    "Assembly",
    "BeamProperties",
    "Bushing",
    "Cantilever",
    "CantileverResult",
    "DeadLoad",
    "Equilibrium",
    "EquilibriumProblem",
    "ExoEquilibrium",
    "ExoFrameResult",
    "Exoskeleton",
    "ExoskeletonOptions",
    "ExoskeletonSolver",
    "ExternalWrench",
    "FrameAngle",
    "HumanModel",
    "InvalidInputError",
    "LiftOptions",
    "LiftResult",
    "LinearConstraint",
    "NotConvergedError",
    "NotFoundError",
    "PinprbmError",
    "Point",
    "PointOnTarget",
    "PointsTogether",
    "Prbm",
    "SolverOptions",
    "SpringJoint",
    "StringConstraint",
    "Subject",
    "SubjectOptions",
    "TipLoad",
    "Trial",
    "TrialExoskeleton",
    "__version__",
    "add_prbm",
    "build_subject",
    "calibrate_bending",
    "cantilever",
    "load_human",
    "load_trial",
    "neutral_configuration",
    "posture",
    "run_lift",
    "single_blas_thread",
    "solve_constraint_force",
    "solve_equilibrium",
    "solve_tip_load",
]
