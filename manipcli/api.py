"""The Python API: load a mechanism, move it, analyse it, sweep it.

:func:`load` gives a :class:`Configuration` (a validated mechanism at one configuration);
:meth:`Configuration.at` moves it to new joint values; :func:`analyze` gives a
:class:`~manipcli.result.Result`; :func:`sweep_grid` closes and analyses a grid of joint values,
as ``manip sweep`` does, and returns numpy arrays (:class:`SweepResult`).
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np
from numpy.typing import ArrayLike

from .analysis import DEFAULT_TOL, INDEX_NAMES, Analysis
from .assembly import Assembly, assemble
from .errors import AnalysisError
from .kinematics import Kinematics, Structure
from .loader import Loaded, load_data, load_file
from .loader import load_text as _load_text
from .model import Mechanism, WeightMatrices, weight_matrix
from .result import Result

if TYPE_CHECKING:  # pragma: no cover
    from .poses import Poses

#: What :func:`load`, :func:`analyze`, :func:`matrices` and :func:`sweep_grid` accept (a name
#: apart from :class:`manipcli.source.Source`, the parsed text of a file).
MechanismSource: TypeAlias = str | os.PathLike[str] | dict[str, Any] | Mechanism | Loaded


class Configuration(Loaded):
    """A validated mechanism at one configuration: what :func:`load` returns.

    It is the mechanism file's model (``mechanism``, its joint variables and reference point
    those of this configuration), the source it came from (``source``, ``file``) and its
    forward kinematics (``kinematics``); :func:`analyze`, :func:`matrices` and
    :func:`sweep_grid` accept it.
    """

    __slots__ = ()

    def __repr__(self) -> str:
        """One line: the mechanism, its file and its joint values (the first eight)."""
        values = list(self.joint_values.items())
        shown = ", ".join(f"{n}={v:.10g}" for n, v in values[:8]) + (f", ... ({len(values)} joints)" if len(values) > 8 else "")
        return f"<Configuration {self.mechanism.name!r} from {self.file}: {shown}>"

    @property
    def poses(self) -> Poses:
        """Where each contact, link and joint is in the world at this configuration
        (:class:`~manipcli.poses.Poses`; lengths in the file's unit).

        >>> from manipcli import load
        >>> conf = load("specs/fivebar_a.yaml")
        >>> [round(float(v), 4) for v in conf.poses.contact("cA").position]
        [0.9091, 0.605, 0.0]
        >>> [round(float(v), 4) for v in conf.poses.limb("B").joints[1].origin]
        [0.9958, 0.9208, 0.0]
        """
        from .poses import poses_of  # on first use: most configurations never show their poses

        return poses_of(self.mechanism, self.kinematics)

    @property
    def joint_values(self) -> dict[str, float]:
        """Every joint variable by name, in file order and in the file's units (``angle_unit``
        for revolute joints, the length unit for prismatic ones)."""
        st = self.kinematics.structure
        values = {name: float(v) for name, v in zip(st.joint_names, st.q0 / _file_unit(st), strict=True)}
        # as the file (or at()) gives them, without a round trip through radians
        for limb in self.mechanism.limbs:
            for joint in limb.joints:
                if joint.name in values:
                    values[joint.name] = joint.d if joint.type == "prismatic" else joint.theta
        return values

    def at(
        self, q: Mapping[str, float] | Sequence[float] | np.ndarray, *, solve: Iterable[str] = ()
    ) -> Configuration:
        """The mechanism at new joint values, the chains closed again.

        Parameters
        ----------
        q : mapping or sequence of float
            New joint values in the file's units (``angle_unit`` for revolute joints, the
            length unit for prismatic ones). A mapping names some joints: they are set to the
            values given, the actuated joints it does not name are held at their current
            values, and the passive joints, the actuated ones of ``solve`` and the object's
            pose are solved so that each contact holds again, by continuation from this
            configuration, as ``manip sweep`` reaches the first point of its grid (so the
            mechanism stays on its assembly mode). The rules are those of a sweep's
            ``--vary`` and ``--solve`` (``docs/sweeps.md``, "What is held"): the joints named
            and held together at most as many as the degrees of freedom here, and
            independent. A sequence gives every joint, in file order (as
            :attr:`joint_values`): the values must close the chains, and only the object's
            pose is solved.
        solve : iterable of str
            Actuated joints that a mapping ``q`` does not name, solved by the closure instead
            of held (a redundant system, where holding every actuator cannot close).

        Returns
        -------
        Configuration
            The same mechanism at the new configuration: its joint variables set, the
            reference point ``object.position`` carried with the object (as in a sweep), the
            contact data given in the world (``frame: world``) carried with their links; a
            sticking contact (point, fingers, lines, planes) keeps its point on its link, its
            normal and tangent turned with the object (``docs/sweeps.md``).

        Raises
        ------
        AnalysisError
            When a joint is unknown, when more joints are named than can move independently,
            when the joints named and held cannot all be fixed (the message says what to
            name in ``solve``), when a contact cannot be closed (a sticking contact without
            its normal), or when the chains cannot be closed there.
        ValueError, TypeError
            When ``q`` is not a mapping of numbers or a vector of one finite number per joint.

        Examples
        --------
        One actuated joint moved: the other, j5, is held; the passive joints follow.

        >>> one = load("specs/fivebar_a.yaml").at({"j1": 0.7})
        >>> {k: round(v, 4) for k, v in one.joint_values.items()}
        {'j1': 0.7, 'j2': -0.8864, 'j5': 2.3995, 'j4': -2.7875, 'j3': 3.3432}

        The five-bar of section 5, its two actuated joints moved; back at the file's values,
        the file's numbers:

        >>> m = load("specs/fivebar_a.yaml")
        >>> moved = m.at({"j1": 0.7, "j5": 2.3})
        >>> {k: round(v, 4) for k, v in moved.joint_values.items()}
        {'j1': 0.7, 'j2': -1.0026, 'j5': 2.3, 'j4': -2.9163, 'j3': 3.4552}
        >>> [round(float(v), 3) for v in analyze(moved)["kinematic"].eigenvalues]
        [9.694, 0.091]
        >>> back = moved.at({"j1": 0.587204, "j5": 2.399493})
        >>> [round(float(v), 1) for v in analyze(back)["kinematic"].eigenvalues]
        [13.4, 0.6]

        Every joint given, in file order: only the object is placed, where it already was.

        >>> same = m.at(list(moved.joint_values.values()))
        >>> bool(np.allclose(same.kinematics.object_point, moved.kinematics.object_point, atol=1e-12))
        True
        """
        from .closure import STATUS_OK, Closure
        from .sweep.grid import finite_number

        st = self.kinematics.structure
        names = st.joint_names
        unit = _file_unit(st)
        if isinstance(q, Mapping):
            unknown = [k for k in q if k not in names]
            if unknown:
                raise AnalysisError(f"no joint named {unknown[0]!r} (joints: {', '.join(names)})")
            given = {str(k): finite_number(v, f"the value of {k!r}") for k, v in q.items()}
            fixed = np.array([n in given for n in names], dtype=bool)
            Q = st.q0.copy()
            for name, v in given.items():
                Q[names.index(name)] = v * unit[names.index(name)]
        else:
            if isinstance(q, (str, bytes)):
                raise TypeError("q must be a mapping {joint: value} or a sequence of every joint's value")
            arr = np.asarray(q, dtype=float)
            if arr.shape != (len(names),):
                raise ValueError(
                    f"q has shape {arr.shape}; a vector of joint values needs one per joint, in file order "
                    f"({len(names)}: {', '.join(names)})"
                )
            if not np.isfinite(arr).all():
                raise ValueError("every joint value must be a finite number")
            fixed = np.ones(len(names), dtype=bool)
            Q = arr * unit
            given = dict(zip(names, arr.tolist(), strict=True))
        solve = [solve] if isinstance(solve, str) else list(solve)
        if solve and fixed.all():
            raise AnalysisError("solve: every joint is given; there is no actuated joint left to solve")
        shown = ", ".join(f"{k} = {v:g}" for k, v in given.items())
        if fixed.all():
            # every joint given: only the object's pose is unknown
            closure = Closure(st, ~fixed, length_scale=assemble(self.kinematics).length_scale)
            sol = closure.solve(closure.initial(Q[None]))
            if sol.status[0] != STATUS_OK:
                raise AnalysisError(
                    f"the joint values ({shown}) do not close the chains: the contacts hold only to a "
                    f"residual of {sol.residual[0]:.3g} (status {sol.status[0]})"
                )
            Q_new, P_new, R_new = sol.state.Q[0], sol.state.P[0], sol.state.R[0]
        else:
            state, status = _continued(self, given, solve)
            if status[0] != STATUS_OK:
                why = _WHY.get(str(status[0]), f"the closure ended with status {status[0]}")
                raise AnalysisError(f"the mechanism cannot be moved to {shown}: {why}")
            Q_new, P_new, R_new = state.Q[0], state.P[0], state.R[0]
        return self._moved(Q_new, P_new, given, R_new)

    def _moved(self, Q: np.ndarray, P: np.ndarray, given: Mapping[str, float], R: np.ndarray | None = None) -> Configuration:
        """This mechanism at the closed configuration ``Q`` (radians, lengths), reference point
        ``P``, the object turned by ``R`` from its orientation here; the joints in ``given`` at
        those values (file units). A sticking contact keeps its point on its link, its normal
        and tangent turned with the object."""
        st = self.kinematics.structure
        moved = st._replace(q0=np.array(Q, dtype=float), p0=np.array(P, dtype=float))
        turns: dict[int, np.ndarray] = {}
        if R is not None:
            from .closure import STICKING

            before, _, _ = st.link_frames(st.q0[None])
            after, _, _ = moved.link_frames(moved.q0[None])
            contacts = list(moved.contacts)
            for i, c in enumerate(contacts):
                if c.type not in STICKING:
                    continue
                # the direction in the link frame that the object carries: link' <- world <- object <- link
                turn = after[c.limb][0, c.link][:3, :3].T @ R @ before[c.limb][0, c.link][:3, :3]
                turns[i] = turn
                contacts[i] = c._replace(
                    z=None if c.z is None else turn @ c.z, x=None if c.x is None else turn @ c.x
                )
            moved = moved._replace(contacts=contacts)
        kin = Kinematics(moved, moved.frames(moved.q0[None]), moved.p0)
        return Configuration(_moved_model(self.mechanism, st, moved, given, turns), self.source, kin)


def _continued(conf: Configuration, given: Mapping[str, float], solve: list[str]) -> tuple[Any, np.ndarray]:
    """The closure of ``conf`` moved to the joint values ``given`` (file units) by continuation
    from its configuration (:class:`~manipcli.sweep.continuation.Continuation`, a grid of one
    point), the joints checked as a sweep checks them: its state and status."""
    from .sweep.continuation import Continuation
    from .sweep.grid import Vary, choose_joints, motions, varied_indices

    vary = [Vary(k, v, v, 1) for k, v in given.items()]
    st = conf.kinematics.structure
    asm = assemble(conf.kinematics)
    idx = varied_indices(st.joint_names, vary)
    _, N, dof = motions(asm, conf.mechanism.weight_matrices(), DEFAULT_TOL)
    choice = choose_joints(st, vary, idx, N, dof, solve=solve)
    scale = np.array([conf.mechanism.angle_scale if not st.prismatic[j] else 1.0 for j in idx])
    state, _, status = Continuation(st, vary, idx, choice.free, asm.length_scale, scale).close()
    return state, status


_WHY = {
    "unreachable": "no continuous motion of the joints named reaches it from the current configuration "
    "(the values lie outside the workspace, or the chains open on the way)",
    "no_convergence": "the closure did not converge there (a singular configuration on the way can cause this)",
    "other_mode": "it is reached only on another assembly mode than the current one",
}


def _file_unit(st: Structure) -> np.ndarray:
    """Radians (or lengths) per file unit of each joint variable."""
    return np.where(st.prismatic, 1.0, st.angle_scale)


def _moved_model(
    mech: Mechanism, old: Structure, new: Structure, given: Mapping[str, float], turns: Mapping[int, np.ndarray] | None = None
) -> Mechanism:
    """The mechanism file's model at the configuration of ``new``: each joint's variable (those
    in ``given`` as given, in file units), the reference point, and the contact data given in
    the world moved rigidly with its link; the normal and tangent of a sticking contact
    (``turns``: its index -> the turn of its directions in its link's frame) carried by the
    object instead."""
    turns = turns or {}
    data = mech.model_dump(exclude_unset=True)
    where = {name: j for j, name in enumerate(new.joint_names)}
    for limb in data["limbs"]:
        for joint in limb.get("joints", []):
            j = where.get(joint.get("name"))
            if j is None:
                continue
            key = "d" if new.prismatic[j] else "theta"
            if joint["name"] in given:
                joint[key] = float(given[joint["name"]])
            elif new.prismatic[j]:
                joint["d"] = float(new.q0[j])
            else:
                joint["theta"] = float(new.q0[j] / new.angle_scale)
    n = len(data["object"]["position"])
    data["object"]["position"] = [float(x) for x in new.p0[:n]]
    if turns or any(c.get("frame") == "world" for c in data["contacts"]):
        before, _, _ = old.link_frames(old.q0[None])
        after, _, _ = new.link_frames(new.q0[None])
        for i, (contact, spec) in enumerate(zip(data["contacts"], new.contacts, strict=True)):
            world = contact.get("frame") == "world"
            if not world and i not in turns:
                continue
            T0, T1 = before[spec.limb][0, spec.link], after[spec.limb][0, spec.link]
            turn = T1[:3, :3] @ T0[:3, :3].T
            for key in ("position", "normal", "tangent", "axis"):
                v = contact.get(key)
                if v is None or (key == "position" and not world):
                    continue
                w = np.zeros(3)
                w[: len(v)] = v
                if key == "position":
                    w = turn @ (w - T0[:3, 3]) + T1[:3, 3]
                elif i in turns and key in ("normal", "tangent"):  # carried by the object
                    w = (T1[:3, :3] @ turns[i] @ T0[:3, :3].T @ w) if world else turns[i] @ w
                else:
                    w = turn @ w
                contact[key] = [float(x) for x in w[: len(v)]]
    return Mechanism.model_validate(data)


def load(source: MechanismSource) -> Configuration:
    """A validated mechanism from a file path (``-``: standard input), a dict or a
    :class:`~manipcli.model.Mechanism`.

    Raises :class:`~manipcli.errors.InputError` listing every problem found, each with its
    file, line and column (line and column 0 for a dict or a model, which have none).
    """
    if isinstance(source, Configuration):
        return source
    if isinstance(source, Loaded):
        return Configuration(*source)
    if isinstance(source, Mechanism):
        # the model's own validation does not see across keys (a contact's limb, a link's
        # index, ...): the file's checks run on its data
        return Configuration(*load_data(source.model_dump(exclude_unset=True), file="<Mechanism>"))
    if isinstance(source, dict):
        return Configuration(*load_data(source))
    if isinstance(source, (str, os.PathLike)):
        return Configuration(*load_file(os.fspath(source)))
    raise TypeError(
        "a mechanism is a file path, a dict, a manipcli.Mechanism or what manipcli.load returned, "
        f"not {type(source).__name__}"
    )


def load_text(text: str, file: str = "<string>") -> Configuration:
    """Parse and validate mechanism YAML text; ``file`` names it in error messages."""
    return Configuration(*_load_text(text, file))


def matrices(source: MechanismSource) -> Assembly:
    """The assembled ``J~, G~, H, J, G`` (with ``J_a``, ``J_p``) of a mechanism."""
    return assemble(load(source).kinematics)


WeightInput: TypeAlias = float | Sequence[float] | Sequence[Sequence[float]] | np.ndarray | None
"""A weight as the mechanism file gives it: a positive number, the diagonal, or a full matrix."""


def analyze_matrices(
    J_a: ArrayLike,
    J_p: ArrayLike,
    G: ArrayLike,
    *,
    Wu: WeightInput = None,
    Wq: WeightInput = None,
    Ww: WeightInput = None,
    Wtau: WeightInput = None,
    tol: float = DEFAULT_TOL,
    length_scale: float = 1.0,
    force_rows: int | None = None,
    prismatic: Sequence[bool] | np.ndarray | None = None,
    offset: ArrayLike | None = None,
) -> Analysis:
    """The analysis of a mechanism given by its matrices: mobility and statics dimensions,
    the six indices, the rank decisions and the bases, without a mechanism file.

    This is what :func:`analyze` computes from the file's matrices (it calls this function),
    for matrices that come from elsewhere (another kinematics library, a paper). The result is
    :attr:`Result.analysis <manipcli.result.Result.analysis>` of the file-level call: its
    ``mobility``, ``statics``, ``indices`` (``an["kinematic"]`` as ``result["kinematic"]``),
    ``warnings``, ``decisions`` and ``bases``.

    Parameters
    ----------
    J_a, J_p : the constraint ``J = [J_a J_p]`` of the actuated and passive joints, shapes
        (t, q_a) and (t, q_p) (a dimension may be 0: ``np.zeros((t, 0))``), as ``manip
        matrices`` writes them; the constraint is ``J_a qd_a + J_p qd_p = G^T u``.
    G : the grasp matrix, shape (d, t), ``d`` 3 (planar: ``u = [vx, vy, wz]``) or 6 (spatial:
        ``[v; w]``), contact forces to the object wrench about the reference point ``p``.
    Wu, Wq, Ww, Wtau : the weights of the norms of twists, joint rates, wrenches and torques
        (default identity), each a positive number, the list of a diagonal, or a symmetric
        positive definite matrix (d x d or q_a x q_a), checked as in a mechanism file.
    tol : relative tolerance of the rank decisions (``--tol``): singular values at or below
        ``tol * max(1, sigma_max)`` of the dimensionless constraint count as zero.
    length_scale : the mechanism's length ``l``: ranks are decided with lengths in units of it
        (default 1, the matrices as given; :func:`analyze` passes the distance from the
        mechanism's centroid to its farthest joint or contact, so that no decision depends on
        the file's unit of length). With ``l != 1``, ``force_rows`` and ``prismatic`` say which
        rows and joints carry lengths.
    force_rows : how many of the first rows of ``J`` (and columns of ``G``) are force rows
        (linear velocity components); needed when ``length_scale`` is not 1.
    prismatic : per column of ``[J_a J_p]``, whether the joint is prismatic (default none).
    offset : ``p - c``, shape (3,) or (2,), when ``G`` is written about a point ``c`` other than
        the reference point ``p`` (default 0): ranks are decided about ``c`` and the results
        expressed at ``p`` (:func:`analyze` decides them about the mechanism's centroid).

    Returns
    -------
    Analysis
        :class:`~manipcli.analysis.Analysis`; ``analysis["kinematic"].eigenvalues`` and so on.

    Raises
    ------
    ValueError
        Matrices of inconsistent shapes or with non-finite entries, a weight of the wrong size or
        not symmetric positive definite, a tolerance out of range.

    Examples
    --------
    A planar 2R arm (links 1 and 1) welded to the object at its tip, ``p`` at the tip, elbow
    at 90 degrees: ``u = J qd`` with the rows ``vx, vy, wz`` of its Jacobian, ``G = I``:

    >>> J = np.array([[-1.0, -1.0], [1.0, 0.0], [1.0, 1.0]])
    >>> an = analyze_matrices(J, np.zeros((3, 0)), np.eye(3))
    >>> an.mobility["dof"], [round(float(v), 4) for v in an["kinematic"].eigenvalues]
    (2, [4.5616, 0.4384])

    The eigenvalues are those of ``J^T J = [[3, 2], [2, 2]]``, ``(5 ± sqrt(17)) / 2``.
    """
    from .analysis import analyze_stack, matrices_layout

    Ja, Jp, Gm, layout, r = matrices_layout(
        J_a, J_p, G, length_scale=length_scale, force_rows=force_rows, prismatic=prismatic, offset=offset
    )
    d, q_a = Gm.shape[0], Ja.shape[1]
    weights = WeightMatrices(
        _weight(Wu, "Wu", d), _weight(Wq, "Wq", q_a), _weight(Ww, "Ww", d), _weight(Wtau, "Wtau", q_a)
    )
    stacked = analyze_stack(
        Ja[None], Jp[None], Gm[None], layout, weights, offset=r[None], tol=tol, details=True
    )
    return stacked[0]


def _weight(spec: WeightInput, name: str, size: int) -> np.ndarray:
    """A weight of the matrix-level API as a matrix, checked as the mechanism file's are."""
    from .semantics import _weight_problems

    if spec is None:
        return np.eye(size)
    W = np.asarray(spec, dtype=float)
    if W.ndim > 2 or (W.ndim == 2 and W.shape[0] != W.shape[1]) or not np.isfinite(W).all():
        raise ValueError(f"{name}: a weight is a positive number, a diagonal or a square matrix of finite numbers")
    if W.ndim == 2 and not (W - np.diag(np.diag(W))).any():
        W = np.diag(W)  # a diagonal matrix is checked as its diagonal, as the file's diagonal weights are
    value: Any = float(W) if W.ndim == 0 else W.tolist()
    problems = _weight_problems(value, (name,), size)
    if problems:
        raise ValueError(f"{name}: {problems[0].message}")
    return weight_matrix(value, size)


def analyze(
    source: MechanismSource, *, tol: float = DEFAULT_TOL, polytopes: bool = False, poses: bool = False,
    cone_edges: int | None = None, torque_scale: float | None = None, load_wrench: Any = None, task: str = "all",
) -> Result:
    """Analyse a mechanism (a path, a dict, a :class:`~manipcli.model.Mechanism`, or what
    :func:`load` or :meth:`Configuration.at` returned).

    ``polytopes``: also the capacity polytopes of the actuator limits
    (:attr:`~manipcli.result.Result.polytopes`, computed when first used); one that cannot
    be computed is a :class:`~manipcli.result.NotComputed` with the reason, and a warning.
    ``poses``: the JSON (:meth:`~manipcli.result.Result.to_dict`) also carries the key ``poses``
    (:attr:`~manipcli.result.Result.poses`, there in any case).
    ``cone_edges``, ``torque_scale``, ``load_wrench``: the friction analysis's options
    (:attr:`~manipcli.result.Result.closure`, ``docs/closure.md``); ``load_wrench`` replaces the file's
    ``object.load``.
    ``task``: ``translation`` or ``rotation`` projects every index onto those task coordinates
    (:mod:`manipcli.taskproj`; ``all``, the default, does not), the capacity polytopes too
    (:func:`manipcli.polytope.task_polytope`: the velocity polytope's shadow, the force
    polytope's slice).

    Examples
    --------
    >>> r = analyze("specs/fivebar_a.yaml")
    >>> [round(float(v), 1) for v in r["kinematic"].eigenvalues]
    [13.4, 0.6]
    >>> p = analyze("specs/fivebar_a_limits.yaml", polytopes=True).polytopes
    >>> round(p["velocity_polytope"].volume, 2), len(p["force_polytope"].unbounded)
    (11.34, 1)
    """
    from .analysis import Layout
    from .singular import lost_at, lost_words

    loaded = load(source)
    mech = loaded.mechanism
    asm = assemble(loaded.kinematics)
    weights = mech.weight_matrices()
    # the one path: the matrices' analysis, its ranks decided about the mechanism's centroid
    an = analyze_matrices(
        asm.J_a, asm.J_p, asm.G_centre, Wu=weights.W_u, Wq=weights.W_q, Ww=weights.W_w, Wtau=weights.W_tau,
        tol=tol, length_scale=asm.length_scale, force_rows=asm.n_force_rows,
        prismatic=np.concatenate([asm.prismatic[asm.actuated], asm.prismatic[~asm.actuated]]),
        offset=asm.reference_point - asm.centre,
    )
    closure_options = closure_options_of(cone_edges, torque_scale, load_wrench, asm.d)
    if load_wrench is not None:
        from .friction import OptionError, has_friction
        from .registry import CLOSURE

        if not has_friction(mech, CLOSURE[0].on):
            raise OptionError("load", "a load is balanced by the friction analysis, and no contact of this file gives "
                              "`friction` (or `torsional_friction`): give the contacts' friction coefficients "
                              "(0 for frictionless) (docs/closure.md)")
    if task != "all":
        an = _projected(an, asm, weights, tol, task)
        return Result(mech, loaded.file, loaded.kinematics, asm, an, loaded.warnings, polytopes_asked=polytopes,
                      poses_asked=poses, task=task, closure_options=closure_options)
    # the directions lost at a singular configuration, against the regular ones nearby
    st = loaded.kinematics.structure
    here = {name: (np.asarray(ix.eigenvalues, dtype=float), ix.zero, ix.infinite) for name, ix in an.indices.items()}
    lost = lost_at(st, Layout.of(asm), weights, tol, st.q0, st.p0, here)
    if lost:
        an.lost.update({name: (what.zero, what.infinite) for name, what in lost.items()})
        an.warnings.append(lost_words({name: (what, len(here[name][0]) + here[name][2]) for name, what in lost.items()}))
    return Result(mech, loaded.file, loaded.kinematics, asm, an, loaded.warnings, polytopes_asked=polytopes, poses_asked=poses,
                  closure_options=closure_options)


def closure_options_of(cone_edges: int | None, torque_scale: float | None, load: Any, d: int) -> tuple[tuple[str, Any], ...]:
    """The friction analysis's options checked (``docs/closure.md``): a
    :class:`~manipcli.friction.OptionError` (a :class:`ValueError`) in words."""
    from .friction import MAX_CONE_EDGES, MIN_CONE_EDGES, OptionError

    out: list[tuple[str, Any]] = []
    if cone_edges is not None:
        if isinstance(cone_edges, bool) or not isinstance(cone_edges, int) or not MIN_CONE_EDGES <= cone_edges <= MAX_CONE_EDGES:
            raise OptionError("cone_edges", f"cone_edges must be a whole number from {MIN_CONE_EDGES} to {MAX_CONE_EDGES}, not {cone_edges!r}")
        out.append(("cone_edges", cone_edges))
    if torque_scale is not None:
        if not (isinstance(torque_scale, (int, float)) and math.isfinite(torque_scale) and torque_scale > 0):
            raise OptionError("torque_scale", f"torque_scale must be a positive length, not {torque_scale!r}")
        out.append(("torque_scale", float(torque_scale)))
    if load is not None:
        w = np.asarray(load, dtype=float).ravel()
        if w.size != d or not np.all(np.isfinite(w)):
            raise OptionError("load", f"a load has {d} finite components (a wrench at p, task coordinates), not {np.asarray(load).size}")
        out.append(("load", tuple(float(v) for v in w)))
    return tuple(out)


def _projected(an: Any, asm: Any, weights: Any, tol: float, task: str) -> Any:
    """``an`` with its indices projected onto the task coordinates of ``task``
    (:mod:`manipcli.taskproj`): those of the mechanism whose other object coordinates are extra
    passive joints; its mobility and statics dimensions stay the mechanism's."""
    import dataclasses

    from .analysis import Layout, analyze_stack
    from .taskproj import augmented

    q_a = int(asm.actuated.sum())
    prismatic = np.concatenate([asm.prismatic[asm.actuated], asm.prismatic[~asm.actuated]])
    layout = Layout(asm.planar, np.arange(len(prismatic)) < q_a, prismatic, asm.n_force_rows, asm.length_scale)
    offset = (asm.reference_point - asm.centre)[None]
    J_p, wide = augmented(asm.J_a[None], asm.J_p[None], asm.G_centre[None], offset, layout, task)
    proj = analyze_stack(asm.J_a[None], J_p, asm.G_centre[None], wide, weights, offset=offset, tol=tol, details=True)[0]
    said = [w for w in proj.warnings if w not in an.warnings]
    return dataclasses.replace(an, indices=proj.indices, warnings=[*an.warnings, *said])


# --- sweeps -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class IndexGrid:
    """One index over a sweep's grid: arrays of the grid's shape (``eigenvalues`` with one more
    axis). Where a point did not close every entry is NaN.

    ``eigenvalues`` holds each point's finite eigenvalues, descending, zeros included, as
    :attr:`manipcli.analysis.Index.eigenvalues`, padded with NaN to the largest number at any
    point (the number can change from point to point, at singular configurations); ``zero`` and
    ``infinite`` count the zero and the infinite ones (as floats, NaN where not closed);
    ``min``, ``max``, ``isotropy`` and ``volume`` are the statistics of
    :func:`manipcli.sweep.summaries` (``inf`` where infinite, NaN where undefined), which count
    the directions lost at a singular point (isotropy 0 there).
    """

    eigenvalues: np.ndarray
    zero: np.ndarray
    infinite: np.ndarray
    min: np.ndarray
    max: np.ndarray
    isotropy: np.ndarray
    volume: np.ndarray

    @property
    def dimension(self) -> np.ndarray:
        """The number of eigenvalues at each point, finite and infinite (NaN where not closed).
        It drops where the space of the index shrinks, at some exact singularities: the
        statistics there count each lost direction as the 0 or infinite eigenvalue it went to
        (``docs/sweeps.md``, "Where an index loses a dimension")."""
        return np.where(np.isnan(self.infinite), np.nan, (~np.isnan(self.eigenvalues)).sum(axis=-1) + self.infinite)


@dataclass(frozen=True)
class PolytopeGrid:
    """One capacity polytope over a sweep's grid: its measures (:data:`manipcli.sweep.POLYTOPE_MEASURES`)
    as arrays of the grid's shape, NaN where a point did not close (or, with a warning, where the
    polytope could not be computed there).

    ``volume`` is that of the polytope's bounded part in its own dimension (:attr:`dimension`
    of :class:`~manipcli.polytope.Polytope`); ``radius_translation`` and ``radius_rotation`` its
    inscribed radii of pure translations and rotations (``inf`` along unbounded directions);
    ``unbounded`` how many directions it is unbounded along (as floats).
    """

    volume: np.ndarray
    radius_translation: np.ndarray
    radius_rotation: np.ndarray
    unbounded: np.ndarray


@dataclass(frozen=True)
class SweepResult:
    """A sweep as numpy arrays, every one of the grid's ``shape`` first (C order: the last
    varied joint varies fastest, as the rows of ``manip sweep``).

    Attributes
    ----------
    name : the mechanism's name.
    joints : every joint's name, in file order.
    varied : the varied joints, one per axis of the grid.
    values : per axis, the varied joint's values (file units), shape (n_i,).
    status : shape ``shape``, str: ``ok``, ``beyond_limits``, ``unreachable``, ``no_convergence``
        or ``other_mode`` (``docs/sweeps.md``).
    residual : largest dimensionless residual of the closure (NaN where none was tried).
    q : every joint variable after closure, shape ``shape + (len(joints),)``, file units; where
        a point did not close, only the varied joints have a value (the others are NaN).
    object : the reference point after closure, shape ``shape + (2 or 3,)`` (2 in a planar
        file); NaN where not closed.
    margin : the smallest margin of the rank decisions.
    mobility, statics : every dimension of ``manip analyze`` by name, as floats (NaN where not
        closed).
    indices : every index by name (:class:`IndexGrid`); ``result[name]`` is the same.
    polytopes : with ``polytopes=True``, the capacity polytopes whose limits every actuated
        joint has in the file, by name (``velocity_polytope``, ``force_polytope``;
        :class:`PolytopeGrid`); else empty.
    warnings : the analysis's warnings by flat grid index, where there are some (and why a
        polytope could not be computed at a point).
    notes : what the closure found that a user should hear of (a grid out of reach).
    held : the actuated joints held at the file's values (not varied, not in ``solve``).
    solved : the actuated joints of ``solve``, solved by the closure.
    """

    name: str
    joints: list[str]
    varied: list[str]
    values: tuple[np.ndarray, ...]
    status: np.ndarray
    residual: np.ndarray
    q: np.ndarray
    object: np.ndarray
    margin: np.ndarray
    mobility: dict[str, np.ndarray]
    statics: dict[str, np.ndarray]
    indices: dict[str, IndexGrid]
    polytopes: dict[str, PolytopeGrid] = field(default_factory=dict)
    warnings: dict[int, list[str]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    held: list[str] = field(default_factory=list)
    solved: list[str] = field(default_factory=list)

    @property
    def shape(self) -> tuple[int, ...]:
        """The grid's shape, one axis per varied joint."""
        return tuple(len(v) for v in self.values)

    @property
    def ok(self) -> np.ndarray:
        """Where the chains closed (status ``ok``, or ``beyond_limits`` where a joint lies
        outside its ``position_limit``): the points analysed."""
        return np.isin(self.status, ("ok", "beyond_limits"))

    def __getitem__(self, name: str) -> IndexGrid:
        return self.indices[name]


VarySpec: TypeAlias = Mapping[str, Sequence[float]] | Iterable[str]


def sweep_grid(
    source: MechanismSource,
    vary: VarySpec,
    *,
    tol: float = DEFAULT_TOL,
    solve: Iterable[str] = (),
    progress: bool | Callable[[str, int, int], None] | None = None,
    jobs: int = 1,
    polytopes: bool = False,
) -> SweepResult:
    """Close and analyse a grid of joint values, as ``manip sweep`` does; the rows as arrays.

    Parameters
    ----------
    source : a mechanism (anything :func:`load` accepts); the grid is closed by continuation
        from its configuration.
    vary : mapping or iterable of str
        The varied joints, in the order of the grid's axes: ``{joint: (start, stop, n)}``, ``n``
        evenly spaced values from ``start`` to ``stop`` in the file's units (spaced as
        ``--vary`` spaces them), or the strings of ``manip sweep --vary``,
        ``"JOINT=START:STOP:N"``. The rules are the command's (``docs/sweeps.md``, "What is
        held"): the actuated joints not varied are held at the file's values, the varied and
        held joints together at most as many as the degrees of freedom and independent, at
        most 1,000,000 points.
    tol : relative tolerance of the rank decisions.
    solve : actuated joints solved by the closure as well, instead of held (``--solve``).
    progress : ``True`` draws the command's progress bars (points closed, points analysed,
        with the time left) on standard error, wherever it goes (a notebook shows them too); a
        callable is called as ``progress(stage, done, total)``, ``stage`` ``"closing"`` or
        ``"analysing"``, ``done`` the points finished so far, after each block of them.
    jobs : processes closing and analysing the grid (``--jobs``), from 1 to 256; no more
        start than the CPUs this process may use (:func:`manipcli.sweep.usable_cpus`) and the
        chunks of the grid (:func:`manipcli.sweep.worker_count`). The arrays are the same with
        any ``jobs``.
    polytopes : also measure the capacity polytopes of the actuator limits at every closed
        point (:attr:`SweepResult.polytopes`); NaN, and a warning, where one cannot be computed.

    Returns
    -------
    SweepResult
        Arrays of the grid's shape: status, joints, object, dimensions and, per index, the
        eigenvalues and their statistics. Every closed point holds the numbers of
        :func:`analyze` of its configuration (the same code).

    Raises
    ------
    ValueError, TypeError
        A malformed ``vary`` (not a number, a count below 1, a grid too large).
    AnalysisError
        A joint unknown or varied twice, more joints varied than can move independently, held
        joints that cannot all be fixed (:class:`~manipcli.sweep.VaryError`, saying what to
        name in ``solve``), or a contact that is not bilateral.

    Examples
    --------
    The five-bar over a 3 x 3 grid of its actuated joints around the file's configuration:

    >>> s = sweep_grid("specs/fivebar_a.yaml", {"j1": (0.4, 0.8, 3), "j5": (2.3, 2.5, 3)})
    >>> s.shape, s.varied, bool(s.ok.all())
    ((3, 3), ['j1', 'j5'], True)
    >>> s["kinematic"].isotropy.round(3)
    array([[0.459, 0.391, 0.275],
           [0.213, 0.2  , 0.118],
           [0.018, 0.015, 0.013]])

    The passive force index has an infinite eigenvalue everywhere (a load along the first
    link costs no passive torque), so its largest eigenvalue is infinite and its isotropy 0:

    >>> ix = s["passive_force"]
    >>> float(ix.infinite[0, 0]), float(ix.max[0, 0]), float(ix.isotropy[0, 0])
    (1.0, inf, 0.0)

    With j1 held and j5 turned down, the chain opens: those points are ``unreachable``, and
    only their grid values are known.

    >>> t = sweep_grid("specs/fivebar_a.yaml", {"j1": (0.587204, 0.587204, 1), "j5": (2.4, -0.6, 6)})
    >>> t.status
    array([['ok', 'ok', 'ok', 'ok', 'unreachable', 'unreachable']], dtype='<U11')
    >>> t["kinematic"].isotropy.round(3)
    array([[0.211, 0.141, 0.066, 0.015,   nan,   nan]])
    >>> t.q[0, -1].tolist()
    [0.587204, nan, -0.6, nan, nan]
    """
    from .sweep import MAX_JOBS, Sweep, check_grid, start_workers, vary_list, worker_count
    from .sweep.workers import sweep_warm_up

    if isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)) or not 1 <= jobs <= MAX_JOBS:
        raise ValueError(f"jobs must be a whole number from 1 to {MAX_JOBS}, not {jobs!r}")
    if progress is not None and not isinstance(progress, bool) and not callable(progress):
        raise TypeError(f"progress must be True, False, None or a callable, not {type(progress).__name__}")
    loaded = load(source)
    specs = vary_list(vary)
    check_grid(specs)
    sw = Sweep(loaded, specs, tol=tol, solve=[solve] if isinstance(solve, str) else list(solve), polytopes=polytopes)
    with contextlib.ExitStack() as stack:
        tell = _sweep_progress(stack, progress, sw.size)
        workers = worker_count(int(jobs), sw)
        pool = None
        if workers > 1:
            pool = start_workers(workers, sweep_warm_up(sw))
            stack.callback(pool.shutdown, wait=True, cancel_futures=True)
        return _sweep_arrays(sw, loaded, specs, tell, pool)


def _sweep_progress(
    stack: contextlib.ExitStack, progress: bool | Callable[[str, int, int], None] | None, total: int
) -> dict[str, Callable[[int], None]]:
    """The progress counters of a sweep: stage name to ``step(k)``, ``k`` more points done."""
    if not progress:
        return {}
    if progress is True:
        from .progress import sweep_bars

        bars, closing, analysing = sweep_bars(total)
        stack.enter_context(bars)
        return {"closing": closing, "analysing": analysing}
    assert callable(progress)
    report = progress
    counters: dict[str, Callable[[int], None]] = {}
    for stage in ("closing", "analysing"):
        done = [0]

        def step(k: int, stage: str = stage, done: list[int] = done) -> None:
            done[0] = min(done[0] + int(k), total)
            report(stage, done[0], total)

        counters[stage] = step
    return counters


def _sweep_arrays(
    sw: Any, loaded: Configuration, specs: list[Any], tell: dict[str, Callable[[int], None]], pool: Any
) -> SweepResult:
    """Close and analyse the grid of ``sw`` (in the workers of ``pool`` where there is one)."""
    from .closure import STATUS_OK
    from .sweep import POLYTOPE_MEASURES, SUMMARY, summaries

    st = sw.structure
    state, residual, status = sw.close(tell.get("closing"), pool)
    n, shape = sw.size, sw.shape
    closed = status == STATUS_OK
    k = 2 if st.planar else 3
    q = state.Q / _file_unit(st)
    q[~closed] = np.nan
    q[:, sw.idx] = sw.grid_file_values(np.arange(n))[:, sw.continuation.joint_axes]  # as the grid gives them, as the CSV rows
    status = sw.beyond_limits(q, status)  # closed and analysed, outside a joint's position_limit
    place = state.P[:, :k].copy()
    place[~closed] = np.nan
    margin = np.full(n, np.nan)
    mobility = {key: np.full(n, np.nan) for key in sw.base.mobility}
    statics = {key: np.full(n, np.nan) for key in sw.base.statics}
    parts: dict[str, list[tuple[np.ndarray, np.ndarray, int, int, dict[str, np.ndarray]]]] = {
        name: [] for name in INDEX_NAMES
    }
    warnings: dict[int, list[str]] = {}
    measures = {name: np.full((n, len(POLYTOPE_MEASURES)), np.nan) for name in sw.limits}
    ok_points = np.nonzero(closed)[0]
    chunks = [ok_points[start : start + sw.chunk] for start in range(0, len(ok_points), sw.chunk)]
    evaluate = sw.evaluator.analyse  # a chunk's evaluation, as the command's rows have it
    if pool is not None:
        futures = [pool.submit(evaluate, state.Q[c], state.P[c], state.R[c] if sw.carries else None) for c in chunks]
        results = (f.result() for f in futures)
    else:
        results = (evaluate(state.Q[c], state.P[c], state.R[c] if sw.carries else None) for c in chunks)
    analysing = tell.get("analysing")
    if analysing and n > len(ok_points):
        analysing(n - len(ok_points))  # the points not closed: nothing to analyse
    for chunk, (stacked, measured) in zip(chunks, results, strict=True):
        if analysing:
            analysing(len(chunk))
        if measured is not None:
            for name, values in measured.values.items():
                measures[name][chunk] = values
            for p, said in zip(chunk.tolist(), measured.notes, strict=True):
                if said:
                    warnings.setdefault(p, []).extend(said)
        for g in stacked.groups:
            pts = chunk[g.idx]
            margin[pts] = g.margins
            for key, v in g.mobility.items():
                mobility.setdefault(key, np.full(n, np.nan))[pts] = v
            for key, c in g.statics.items():
                statics.setdefault(key, np.full(n, np.nan))[pts] = c
            for name in INDEX_NAMES:
                ix = g.indices[name]
                stats = summaries(ix.eigenvalues, ix.zero, ix.infinite, *g.lost_counts(name))
                parts[name].append((pts, ix.eigenvalues, ix.zero, ix.infinite, stats))
            for p, said in zip(pts.tolist(), g.warnings, strict=True):
                if said:
                    warnings[p] = list(said) + warnings.get(p, [])
    indices = {}
    for name in INDEX_NAMES:
        width = max((lam.shape[1] for _, lam, _, _, _ in parts[name]), default=0)
        lam_all = np.full((n, width), np.nan)
        counts = {"zero": np.full(n, np.nan), "infinite": np.full(n, np.nan)}
        stats = {key: np.full(n, np.nan) for key in SUMMARY}
        for pts, lam, zero, infinite, s in parts[name]:
            lam_all[pts, : lam.shape[1]] = lam
            counts["zero"][pts], counts["infinite"][pts] = zero, infinite
            for key in stats:
                stats[key][pts] = s[key]
        indices[name] = IndexGrid(
            lam_all.reshape(*shape, width), counts["zero"].reshape(shape), counts["infinite"].reshape(shape),
            *(stats[key].reshape(shape) for key in SUMMARY),
        )
    res = np.where(np.isfinite(residual), residual, np.nan)
    return SweepResult(
        name=loaded.mechanism.name,
        joints=list(st.joint_names),
        varied=[v.joint for v in specs],
        values=tuple(v.values for v in specs),
        status=np.asarray(status, dtype=str).reshape(shape),
        residual=res.reshape(shape),
        q=q.reshape(*shape, len(st.joint_names)),
        object=place.reshape(*shape, k),
        margin=margin.reshape(shape),
        mobility={key: v.reshape(shape) for key, v in mobility.items()},
        statics={key: v.reshape(shape) for key, v in statics.items()},
        indices=indices,
        polytopes={
            name: PolytopeGrid(**{key: values[:, k].reshape(shape) for k, key in enumerate(POLYTOPE_MEASURES)})
            for name, values in measures.items()
        },
        warnings=warnings,
        notes=list(sw.notes),
        held=list(sw.held),
        solved=list(sw.solved),
    )


__all__ = [
    "Configuration",
    "IndexGrid",
    "PolytopeGrid",
    "SweepResult",
    "analyze",
    "analyze_matrices",
    "load",
    "load_text",
    "matrices",
    "sweep_grid",
]
