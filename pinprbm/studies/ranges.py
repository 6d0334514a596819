"""The uncertain inputs of an uncertainty study: their catalogue, default ranges and sources.

The inputs (:data:`DEFAULT_RANGES`, each with its source or stated as an assumption; any of
the sweep's numeric parameters, :data:`pinprbm.studies.sweep.PARAMETERS`, or of the study's
own, :data:`STUDY_PARAMETERS`, may be given another range or added):

==============================  =========  ================  ==================================
input                           unit       default range     source
==============================  =========  ================  ==================================
lower_stiffness, upper_stiffness N m/deg   1.44 to 1.76      the study: 1.44 measured, 1.6 used
pelvis_sagittal_stiffness       N m/deg    x0.5 to x2, log   assumption: the study's 3, a guess
lower_sideways_stiffness        N m/deg    x0.5 to x2, log   the bundled 0.1 (study: 2), a guess
pelvis_frontal/transverse_...   N m/deg    x0.2 to x5, log   assumption: the stiff bushings
pelvis_translation_stiffness    N/m        x0.2 to x5, log   assumption: the stiff bushings
box_mass                        kg         x0.97 to x1.03    its two measurements on stoop1-3
cutoff                          Hz         4 to 8            the range that suits a lift
marker_noise                    mm         1 to 2            the issue; 2 mm: Langenderfer 2008
foot_attachment_height          m          0.30 to 0.40      assumption: the 0.35 m bar, 5 cm
extensor_moment_arm             m          0.05 to 0.06      single-extensor models' span
max_stress                      N/cm^2     40 to 130         Burkhart et al. 2017
specific_tension                N/cm^2     none              acts only through the ratio
l5s1_share                      -          0.10 to 0.25      Christophy 2012; radiographic ROM
mass_<segment>                  -          0.9 to 1.1        assumption, below CV 0.20
com_<segment>                   -          0.95 to 1.05      assumption
==============================  =========  ================  ==================================

(``x`` a factor of the nominal value: the exoskeleton's data, the measured box mass.) The
muscle model's forces depend on its two stresses only through each fascicle's cap, F_max *
max_stress / specific_tension: a range of the specific tension would restate the maximum
stress's, so it has none by default (give one to sample it). Its third choice, the lumbar
rhythm (how a total lumbar flexion is shared between the levels), is L5/S1's share of the
flexion, the levels above sharing the rest in Christophy's proportions: the shipped table is
written at 0.10, 0.125, 0.15, 0.2 and 0.25 and interpolated between them (docs/spine.md).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..body.anthropometry import DE_LEVA_MALE
from ..errors import InvalidInputError, NotFoundError, argument
from ..exo.assembly import DEVICE_OPTIONS, bundled_device, fitting_path
from ..exo.fitting import read_fitting
from ..exo.generate import Discretisation
from ..exo.urdf import read_device
from .inputs import SweepInputs
from .parameters import PARAMETERS, Parameter, lift_value
from .perturbations import foot_point_height
from .sampling import Range

#: The study's inputs that are not sweep parameters: the subject, the markers, the foot points.
STUDY_PARAMETERS: dict[str, Parameter] = {
    p.name: p
    for p in (
        Parameter("marker_noise", "mm", float,
                  "Gaussian noise on every marker coordinate, inverse kinematics re-run",
                  minimum=0.0, positive=False),
        Parameter("foot_attachment_height", "m", float,
                  "height of both foot points above the sole (the heel bar's length)"),
        *(Parameter(f"mass_{s}", "-", float, f"factor of de Leva's {s} mass fraction "
                    "(all renormalised to the weighed mass)") for s in DE_LEVA_MALE),
        *(Parameter(f"com_{s}", "-", float, f"factor of de Leva's {s} CM fraction")
          for s in DE_LEVA_MALE),
    )
}


@dataclass(frozen=True)
class DefaultRange:
    """A default range of an uncertain input, and where it comes from.

    Attributes:
        name: The input (a sweep parameter or one of :data:`STUDY_PARAMETERS`).
        low: Lowest value, or factor of the nominal value if `relative`.
        high: Highest value, or factor.
        log: Log-uniform.
        relative: `low` and `high` are factors of the nominal value.
        source: Where the range comes from, or the assumption it is.
    """

    name: str
    low: float
    high: float
    log: bool = False
    relative: bool = False
    source: str = ""

    def resolve(self, nominal: float) -> Range:
        """The range in the input's unit, around `nominal` if relative."""
        scale = nominal if self.relative else 1.0
        return Range(self.name, self.low * scale, self.high * scale, self.log)


_RATE_GUESS = ("assumption: the study gives one value and no measurement; -50 % to +100 %, "
               "log-uniform (a rate known within a factor)")
_BUSHING = ("assumption: the study takes these directions as rigid, the model's stiff bushing "
            "is itself an assumption; a factor 5 either way, log-uniform")
_MASS = ("assumption: +-10 % of de Leva's fraction (SD 5.8 %), inside the coefficients of "
         "variation below 0.20 that Langenderfer et al. (2008, J Biomech Eng 130:014502) "
         "propagated; renormalised so that the weighed body mass is kept")
_COM = ("assumption: +-5 % of de Leva's CM fraction (on his mean lengths up to 5 mm for the "
        "middle trunk, 9 mm for the thigh)")

DEFAULT_RANGES: tuple[DefaultRange, ...] = (
    DefaultRange("lower_stiffness", 1.44, 1.76,
                 source="the study: 1.44 N m/deg measured, 1.6 used (an 11.2 % correction); "
                 "1.76 the same correction upwards"),
    DefaultRange("upper_stiffness", 1.44, 1.76, source="as lower_stiffness (the same strip)"),
    DefaultRange("pelvis_sagittal_stiffness", 0.5, 2.0, log=True, relative=True,
                 source=_RATE_GUESS),
    DefaultRange("lower_sideways_stiffness", 0.5, 2.0, log=True, relative=True,
                 source=_RATE_GUESS),
    DefaultRange("pelvis_frontal_stiffness", 0.2, 5.0, log=True, relative=True, source=_BUSHING),
    DefaultRange("pelvis_transverse_stiffness", 0.2, 5.0, log=True, relative=True,
                 source=_BUSHING),
    DefaultRange("pelvis_translation_stiffness", 0.2, 5.0, log=True, relative=True,
                 source=_BUSHING),
    DefaultRange("box_mass", 0.97, 1.03, relative=True,
                 source="the box plate's and the feet plates' measurements of the same box on "
                 "stoop1-3 differ by up to 3 % (14.86 to 15.3 kg)"),
    DefaultRange("cutoff", 4.0, 8.0,
                 source="4 to 8 Hz suit a lift (docs/lift.md); 6 Hz the nominal"),
    DefaultRange("marker_noise", 1.0, 2.0,
                 source="the issue's 1-2 mm; Langenderfer et al. (2008) took 2 mm for "
                 "landmarks"),
    DefaultRange("foot_attachment_height", 0.30, 0.40,
                 source="assumption: the heel bar's 0.35 m (pinprbm.exo.design, an "
                 "assumption) +-5 cm"),
    DefaultRange("extensor_moment_arm", 0.05, 0.06,
                 source="the span of single-equivalent-extensor models, 5 cm (Chaffin) to "
                 "6 cm; the compression only"),
    DefaultRange("max_stress", 40.0, 130.0,
                 source="Burkhart et al. (2017, J Orthop Res 36:498): apparent trunk maximum "
                 "stresses of 40 to 130 N/cm^2 against measured extension strength; the muscle "
                 "model's compression only"),
    DefaultRange("l5s1_share", 0.10, 0.25,
                 source="L5/S1's share of the lumbar flexion: Christophy et al. (2012)'s 0.125 "
                 "(the default), and about 0.2 in the segmental sagittal ranges of motion of "
                 "radiographic studies (Pearcy, Portek & Shepherd 1984, Spine 9:294: roughly "
                 "14 of 70 deg, flexion and extension together); 0.10 below the model's, 0.25 "
                 "above the radiographic share; the muscle model's loads only"),
    *(DefaultRange(f"mass_{s}", 0.9, 1.1, source=_MASS) for s in DE_LEVA_MALE),
    *(DefaultRange(f"com_{s}", 0.95, 1.05, source=_COM) for s in DE_LEVA_MALE),
)


def parameter(name: str) -> Parameter:
    """The sweep or study parameter called `name`.

    Raises:
        NotFoundError: No such input (the message lists the known ones).
        InvalidInputError: A parameter that is not a number on a scale (a count, a choice).
    """
    param = PARAMETERS.get(name) or STUDY_PARAMETERS.get(name)
    if param is None:
        raise NotFoundError("uncertain input", name, known_inputs())
    if param.kind is not float:
        raise InvalidInputError(
            f"{name} is a {'count' if param.kind is int else 'choice'}, not a number on a "
            "scale: it cannot be sampled from a range; compare its values with pinprbm sweep"
        )
    return param


def known_inputs() -> list[str]:
    """Every input a study may sample: the sweep's numeric parameters and the study's own."""
    return [n for n, p in PARAMETERS.items() if p.kind is float] + list(STUDY_PARAMETERS)


def input_table() -> str:
    """The inputs with their units and default ranges, one a line (for ``--help``)."""
    lines = []
    defaults = {d.name: d for d in DEFAULT_RANGES}
    for name in known_inputs():
        param, default = parameter(name), defaults.get(name)
        if default is None:
            span = "none (add NAME=LOW:HIGH)"
        elif default.relative:
            span = f"x{default.low:g} to x{default.high:g} of nominal"
        else:
            span = f"{default.low:g} to {default.high:g}"
        if default is not None and default.log:
            span += ", log"
        lines.append(f"  {name:<30} {param.unit:<8} {span}")
    return "\n".join(lines)


def nominal_value(inputs: SweepInputs, name: str) -> float:
    """The value of input `name` in the nominal run (no study), in the input's unit.

    Raises:
        InvalidInputError: The box mass is not known yet (resolve the options first), or the
            input does not apply to the study's device (:func:`applies`).
    """
    param = parameter(name)
    reason = applies(inputs, name)
    if reason:
        raise InvalidInputError(reason)
    if name == "marker_noise":
        return 0.0
    if name == "foot_attachment_height":
        return foot_point_height(fitting_path(*inputs.device))
    if name in STUDY_PARAMETERS:
        return 1.0  # a factor of de Leva's table
    if param.lift_option is not None:
        value = lift_value(param, inputs.lift)
        if value is None:
            raise InvalidInputError(f"the nominal {name} is not known: resolve the lift options")
        return value
    if param.option is not None:
        if param.option in DEVICE_OPTIONS:  # the study's device, or the bundled device's design
            device = inputs.exoskeleton_options.discretisation or Discretisation()
            value = getattr(device, param.option)
        else:
            value = getattr(inputs.exoskeleton_options, param.option)
        if value is None:  # the strings' rest length: the fitting's, just taut standing
            value = _string_rest_length(inputs)
        return float(value)
    return _device_rates(inputs)[param.joints[0]] / param.to_si


def _string_rest_length(inputs: SweepInputs) -> float:
    """The rest length of the fitting's strings [m], which a study sets to one value for all.

    Raises:
        InvalidInputError: The fitting has no strings, or strings of different lengths.
    """
    path = fitting_path(*inputs.device)
    lengths = sorted({string.rest_length for string in read_fitting(path).strings})
    if len(lengths) != 1:
        raise InvalidInputError(
            f"string_rest_length sets every string of the fitting {path}, whose strings have "
            f"{'no rest length' if not lengths else 'the rest lengths ' + str(lengths)}: there "
            "is no nominal value to compare with; write fittings of the lengths wanted"
        )
    return lengths[0]


def _device_rates(inputs: SweepInputs) -> dict[str, float]:
    """The spring rates of the study's device's joints [N m/rad or N/m], as the runs use them."""
    urdf = inputs.device[0]
    device = bundled_device() if urdf is None else read_device(urdf)
    rates = {spring.joint: spring.stiffness for spring in device.springs}
    rates.update(inputs.exoskeleton_options.interface_stiffness)
    return rates


def applies(inputs: SweepInputs, name: str) -> str | None:
    """Why input `name` cannot act on the study's device, or None if it can.

    The beams' options change the bundled device and not one's own (``exoskeleton``); a
    joint rate needs the device to have the joint; the foot points' height needs one held tip
    on each foot; the foot bushing's rate needs the bushing attachment; the muscle model's
    stresses need the muscle model.
    """
    param = parameter(name)
    urdf = inputs.device[0]
    if param.option in DEVICE_OPTIONS and urdf is not None:
        return (f"{name} changes the bundled exoskeleton, not {argument('exoskeleton', urdf)}: "
                "give a URDF "
                "of the rates wanted, or sample its joints' rates")
    missing = [joint for joint in param.joints if joint not in _device_rates(inputs)]
    if missing:
        return f"{name} sets the rate of joint {missing[0]!r}, which the device does not have"
    if name == "foot_stiffness" and inputs.exoskeleton_options.foot_attachment != "bushing":
        return ("foot_stiffness acts only with the bushing foot attachment, and the study's is "
                "hard: sampling it would change nothing")
    if (param.lift_option or "").startswith("spine.") and inputs.lift.spine_model != "muscles":
        return (f"{name} is an input of the muscle model, and the study's spine model is "
                f"{inputs.lift.spine_model!r}: sampling it would change nothing")
    if name == "foot_attachment_height":
        try:
            foot_point_height(fitting_path(*inputs.device))
        except InvalidInputError as error:
            return str(error)
    return None


def parse_range(text: str, default: Range | None = None) -> Range:
    """The range of one ``NAME=LOW:HIGH`` (or ``NAME=LOW:HIGH:log`` / ``:linear``) argument.

    Args:
        text: The argument.
        default: The input's default range, whose scale (log or linear) is kept unless given.

    Raises:
        InvalidInputError: Not NAME=LOW:HIGH, not numbers, LOW >= HIGH, a bound out of the
            input's range; NotFoundError: an unknown input.
    """
    name, sep, values = text.partition("=")
    name = name.strip()
    if not sep:
        raise InvalidInputError(
            f"'{text}' is not NAME=LOW:HIGH (e.g. lower_stiffness=1.44:1.76, "
            "pelvis_sagittal_stiffness=1.5:6:log)"
        )
    param = parameter(name)
    parts = [p.strip() for p in values.split(":")]
    scale = parts.pop() if len(parts) == 3 else None
    if len(parts) != 2 or scale not in (None, "log", "linear"):
        raise InvalidInputError(f"{name}={values}: give LOW:HIGH, LOW:HIGH:log or LOW:HIGH:linear")
    try:
        low, high = float(parts[0]), float(parts[1])
    except ValueError:
        raise InvalidInputError(
            f"{name}={values}: LOW and HIGH must be numbers [{param.unit}]"
        ) from None
    for value in (low, high):
        param.check(value)
    log = default.log if scale is None and default is not None else scale == "log"
    return Range(name, low, high, log)


def study_ranges(
    inputs: SweepInputs, assignments: Sequence[str] = (), only: bool = False
) -> list[Range]:
    """The ranges of a study: the defaults, changed or added to by ``NAME=LOW:HIGH`` arguments.

    Args:
        inputs: The study's inputs (the nominal values of relative ranges).
        assignments: ``NAME=LOW:HIGH[:log|:linear]`` arguments.
        only: Sample only the inputs of `assignments` (the others stay nominal).

    Raises:
        InvalidInputError, NotFoundError: As :func:`parse_range`; an input given twice, or
            `only` without assignments.
    """
    defaults = {d.name: d.resolve(nominal_value(inputs, d.name)) for d in DEFAULT_RANGES
                if applies(inputs, d.name) is None}  # a device of one's own: fewer inputs
    given: dict[str, Range] = {}
    for text in assignments:
        name = text.partition("=")[0].strip()
        if name in given:
            raise InvalidInputError(f"input {name} given more than once")
        given[name] = parse_range(text, defaults.get(name))
        reason = applies(inputs, name)
        if reason:
            raise InvalidInputError(reason)
    if only and not given:
        raise InvalidInputError(
            f"{argument('only')} samples the inputs given as NAME=LOW:HIGH: give some")
    if only:
        return list(given.values())
    ranges = {**defaults, **given}
    return list(ranges.values())
