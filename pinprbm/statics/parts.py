"""A model cut into small parts, so that no ``pin.Data`` spans all of its joints.

Pinocchio's ``Data`` holds tensors of nv x nv x nv entries (the second-order derivatives of
the dynamics) whatever the algorithms used: about 60 nv^3 bytes, 0.5 GB at nv = 200 and 5.8 GB
at nv = 460, the human with two 200-piece beams (pinocchio issue #2949). Statics never needs
them, so the solver cuts the model into parts of at most :data:`MAX_PART_DOFS` degrees of
freedom and gives each part a model and data of its own: memory then grows like N (pieces)
times the part size squared, not like N^3.

A part is a subtree of the model's joints with the subtrees of other parts taken out. It is
rebuilt as a ``pin.Model`` whose top joint hangs from the universe; at each evaluation its top
joint's placement is set to the world placement of the joint it hangs from (in its parent
part), so that the part's kinematics come out directly in world axes. Joints and frames keep
their names. The model is also cut where joints to solve for hang from held ones (the
exoskeleton on the held human): a part with no free joint is then evaluated once per posture
instead of once per iteration.

An uncut model is its own single part, with no copy.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .lookup import frame_id

#: Largest number of degrees of freedom of one part: its Data takes about 16 MB.
MAX_PART_DOFS = 64


@dataclass(eq=False)
class Part:
    """One part of a cut model.

    Attributes:
        model: The part's own model (the original model if it was not cut).
        joints: Ids in the original model of its joints; local joint id i + 1 is joints[i].
        parent: Index of the part it hangs from, -1 for the root part.
        parent_joint: Id in the original model of the joint it hangs from (0: the world).
        top_placement: Placement of its top joint in the frame of `parent_joint`.
        q_index: Configuration indices of the original model, in the part's q order.
        v_index: Velocity indices of the original model, in the part's v order.
        data: The part's data (kinematics of the last evaluated configuration).
        columns: Positions among the free joints of the part's own free joints.
        local_v: Their velocity indices in the part's model.
        column_index: `columns` as a slice where they are contiguous (faster indexing).
        local_index: `local_v` likewise.
        q_slice: `q_index` as a slice where it is contiguous (faster indexing).
        spans_all: Whether the part's joints are all the free joints, in their order (its
            Jacobians are then the free joints' Jacobians as they are).
        evaluations: How often its kinematics were computed (a held part: once per posture).
    """

    model: pin.Model
    joints: np.ndarray
    parent: int
    parent_joint: int
    top_placement: pin.SE3
    q_index: np.ndarray
    v_index: np.ndarray
    data: pin.Data = field(init=False, repr=False)
    columns: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    local_v: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    column_index: slice | np.ndarray = field(default_factory=lambda: slice(0, 0), repr=False)
    local_index: slice | np.ndarray = field(default_factory=lambda: slice(0, 0), repr=False)
    spans_all: bool = False
    q_slice: slice | np.ndarray = field(init=False, repr=False)
    evaluations: int = 0

    def __post_init__(self):
        self.data = self.model.createData()
        self.q_slice = _as_slice(self.q_index)


def _as_slice(indices: np.ndarray) -> slice | np.ndarray:
    """`indices` as a slice if they are consecutive and increasing, else unchanged."""
    if indices.size and np.array_equal(indices, np.arange(indices[0], indices[0] + indices.size)):
        return slice(int(indices[0]), int(indices[0]) + indices.size)
    return indices


def _children(model: pin.Model) -> list[list[int]]:
    children: list[list[int]] = [[] for _ in range(model.njoints)]
    for joint in range(1, model.njoints):
        children[model.parents[joint]].append(joint)
    return children


def cut_joints(model: pin.Model, free_joints: set[int], max_dofs: int = MAX_PART_DOFS) -> list[int]:
    """Return the joints (ids, increasing) at which the model is cut into parts.

    A free joint is cut where it hangs from a held one (so the held part above is evaluated
    once per posture, not once per iteration); then, from the leaves up, the largest
    uncut child subtrees of any joint whose uncut subtree exceeds `max_dofs` are cut off.

    Args:
        model: A model in depth-first joint order.
        free_joints: Ids of the joints solved for.
        max_dofs: Largest number of degrees of freedom of one part.
    """
    children = _children(model)
    cuts = {
        joint for joint in free_joints
        if model.parents[joint] != 0 and model.parents[joint] not in free_joints
    }
    size = np.zeros(model.njoints, dtype=int)
    for joint in range(model.njoints - 1, -1, -1):
        open_children = [c for c in children[joint] if c not in cuts]
        size[joint] = (model.joints[joint].nv if joint else 0) + sum(size[c] for c in open_children)
        open_children.sort(key=lambda c: size[c], reverse=True)
        while size[joint] > max_dofs and open_children:
            largest = open_children.pop(0)
            cuts.add(largest)
            size[joint] -= size[largest]
    return sorted(cuts)


def split_model(model: pin.Model, free_joints: set[int],
                max_dofs: int = MAX_PART_DOFS) -> list[Part]:
    """Cut `model` into parts (root part first, every part after the part it hangs from).

    Args:
        model: A model in depth-first joint order.
        free_joints: Ids of the joints solved for (they decide the cuts, see
            :func:`cut_joints`).
        max_dofs: Largest number of degrees of freedom of one part.
    """
    cuts = cut_joints(model, free_joints, max_dofs)
    if not cuts:
        joints = np.arange(1, model.njoints)
        return [Part(model, joints, -1, 0, pin.SE3.Identity(), np.arange(model.nq),
                     np.arange(model.nv))]
    owner = np.zeros(model.njoints, dtype=int)  # the cut joint (0: root part) of each joint
    for joint in range(1, model.njoints):
        owner[joint] = joint if joint in cuts else owner[model.parents[joint]]
    tops = [0, *cuts]
    part_of_top = {top: index for index, top in enumerate(tops)}
    parts = []
    for top in tops:
        joints = [j for j in range(1, model.njoints) if owner[j] == top]
        parent_joint = model.parents[top] if top else 0
        parent = part_of_top[owner[parent_joint]] if top else -1
        parts.append(_build_part(model, top, joints, parent, parent_joint))
    return parts


def _build_part(model: pin.Model, top: int, joints: list[int], parent: int,
                parent_joint: int) -> Part:
    """Rebuild the joints `joints` of `model` (top joint `top`, 0 for the root) as a model."""
    part = pin.Model()
    part.name = f"{model.name}[{model.names[top]}]" if top else model.name
    part.gravity = model.gravity
    mapping = {0: 0} if top == 0 else {parent_joint: 0}
    q_index, v_index = [], []
    for joint in joints:
        jm = model.joints[joint]
        qs, vs = slice(jm.idx_q, jm.idx_q + jm.nq), slice(jm.idx_v, jm.idx_v + jm.nv)
        placement = pin.SE3.Identity() if joint == top else model.jointPlacements[joint]
        new = part.addJoint(
            mapping[model.parents[joint]], jm, placement, model.names[joint],
            model.effortLimit[vs], model.velocityLimit[vs],
            model.lowerPositionLimit[qs], model.upperPositionLimit[qs],
        )
        part.appendBodyToJoint(new, model.inertias[joint], pin.SE3.Identity())
        mapping[joint] = new
        q_index.extend(range(qs.start, qs.stop))
        v_index.extend(range(vs.start, vs.stop))
    for frame in list(model.frames)[1:]:
        if frame.parentJoint in mapping and (top == 0 or frame.parentJoint != parent_joint):
            part.addFrame(
                pin.Frame(frame.name, mapping[frame.parentJoint], 0, frame.placement,
                          frame.type, frame.inertia),
                False,  # the bodies' inertias were copied with the joints
            )
    top_placement = model.jointPlacements[top] if top else pin.SE3.Identity()
    return Part(part, np.array(joints, dtype=int), parent, parent_joint, top_placement,
                np.array(q_index, dtype=int), np.array(v_index, dtype=int))


class ModelParts:
    """A model's parts, the columns of its free joints in each, and their kinematics.

    One object serves every evaluation of one problem (or of problems with the same free
    joints): it owns the parts' data, so evaluations are made one after the other, and
    :meth:`evaluate` tells them apart by a serial number.

    Args:
        model: A model in depth-first joint order.
        free_v: Velocity indices of the free one-DoF joints, increasing.
        max_dofs: Largest number of degrees of freedom of one part.

    Attributes:
        model: The whole model (names, limits; never given a Data here).
        parts: Root part first, every part after the part it hangs from.
        joint_place: Joint id in `model` -> (part index, joint id in the part's model).
        serial: Number of the last evaluation.
    """

    def __init__(self, model: pin.Model, free_v: np.ndarray, max_dofs: int = MAX_PART_DOFS):
        self.model = model
        free_v = np.asarray(free_v, dtype=int)
        joint_of_v = {model.joints[j].idx_v: j for j in range(1, model.njoints)}
        free_ids = {joint_of_v[int(v)] for v in free_v}
        self.parts = split_model(model, free_ids, max_dofs)
        self.joint_place: dict[int, tuple[int, int]] = {0: (0, 0)}
        column_of_v = {int(v): i for i, v in enumerate(free_v)}
        for index, part in enumerate(self.parts):
            for local, joint in enumerate(part.joints, start=1):
                self.joint_place[int(joint)] = (index, local)
            own = [(column_of_v[int(v)], local_v) for local_v, v in enumerate(part.v_index)
                   if int(v) in column_of_v]
            part.columns = np.array([c for c, _ in own], dtype=int)
            part.local_v = np.array([lv for _, lv in own], dtype=int)
            part.column_index = _as_slice(part.columns)
            part.local_index = _as_slice(part.local_v)
            whole = slice(0, free_v.size)
            part.spans_all = bool(
                part.columns.size == free_v.size == part.model.nv
                and isinstance(part.column_index, slice) and part.column_index == whole
                and isinstance(part.local_index, slice) and part.local_index == whole
            )
        self._last_q: list[np.ndarray | None] = [None] * len(self.parts)
        self._frame_places: dict[str, tuple[int, int]] = {}
        self.serial = 0

    def locate(self, name: str) -> tuple[int, int]:
        """(part index, frame id in the part's model) of the model's frame `name` (memoised).

        Raises:
            NotFoundError: No frame of that name (the known ones are listed).
        """
        place = self._frame_places.get(name)
        if place is None:
            frame = frame_id(self.model, name)
            if len(self.parts) == 1:
                place = (0, frame)
            else:
                part = self.joint_place[self.model.frames[frame].parentJoint][0]
                place = (part, self.parts[part].model.getFrameId(name))
            self._frame_places[name] = place
        return place

    def joint_placement(self, joint: int) -> pin.SE3:
        """World placement of joint `joint` (an id of the whole model) at the last evaluation.

        A view of the part's data: the next :meth:`evaluate` changes it.
        """
        index, local = self.joint_place[joint]
        return self.parts[index].data.oMi[local]

    def frame_placement(self, name: str) -> pin.SE3:
        """World placement of frame `name` at the last evaluation (a view, as above).

        Raises:
            NotFoundError: No frame of that name (the known ones are listed).
        """
        index, local = self.locate(name)
        return self.parts[index].data.oMf[local]

    def evaluate(self, q: np.ndarray) -> int:
        """Run the kinematics (placements, joint Jacobians) of every part at `q`.

        A part whose configuration and parent did not change keeps its kinematics.

        Returns:
            The evaluation's serial number.
        """
        self.serial += 1
        changed = [False] * len(self.parts)
        for index, part in enumerate(self.parts):
            q_part = q[part.q_slice]
            last = self._last_q[index]
            same = last is not None and not (q_part != last).any()
            if part.parent >= 0:
                if same and not changed[part.parent]:
                    continue
                parent = self.parts[part.parent]
                local = self.joint_place[part.parent_joint][1]
                part.model.jointPlacements[1] = parent.data.oMi[local] * part.top_placement
            elif same:
                continue
            pin.computeJointJacobians(part.model, part.data, q_part)
            pin.updateFramePlacements(part.model, part.data)
            part.evaluations += 1
            self._last_q[index] = q_part.copy()
            changed[index] = True
        return self.serial
