"""The closure entry by entry (manipcli/pointwise.py, manipcli/closure.py) against what does not
share its code: the stacked 4x4 forward kinematics of ``manip analyze``, finite differences of
its own residual, and ``manip analyze`` of the configurations a sweep closes."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

import manipcli
from manipcli.assembly import constraint, constraint_at, internal_reference
from manipcli.closure import STATUS_OK, Closure
from manipcli.pointwise import Chains, pick
from manipcli.sweep import Sweep, Vary

import mechanisms as M
from conftest import SPECS
from sweep_rows import assert_csv_rows_equal_analyze


def _arm_pair(spec: str, kind_b: str, link: int | str = 6) -> dict:
    """Two copies of the 6-joint arm of ``spec`` (any DH convention or URDF form), the second
    moved and turned, both fixed to one box: arm a by a ``complete`` contact, arm b by a
    contact of type ``kind_b`` (with an axis where the type needs one)."""
    arm = yaml.safe_load((SPECS / spec).read_text(encoding="utf-8"))
    limb = arm["limbs"][0]
    limbs, contacts = [], []
    for name, base, turn, kind in (("a", [0.0, 0.0, 0.0], 0.0, "complete"), ("b", [0.7, 0.1, 0.0], 0.4, kind_b)):
        joints = [dict(j, name=f"{name}{j['name']}") for j in limb["joints"]]
        joints[0]["theta"] = joints[0].get("theta", 0.0) + turn
        limbs.append({"name": name, "base": {"position": base}, "convention": limb.get("convention", "standard"), "joints": joints})
        contact = {"name": f"{name}_flange", "limb": name, "link": link, "type": kind, "position": [0, 0, 0.1]}
        if kind in ("revolute", "prismatic"):
            contact["axis"] = [0.3, 0.2, 1.0]
        contacts.append(contact)
    return {"name": "pair", "angle_unit": arm.get("angle_unit", "rad"), "object": {"position": [0.35, 0.0, 0.3]},
            "limbs": limbs, "contacts": contacts}


def _closed_chains() -> list[tuple[str, object]]:
    """Closed mechanisms of every joint type and form and every contact type a sweep takes,
    planar and spatial."""
    specs = ["fivebar_a.yaml", "fourbar_fig1d.yaml", "slider_crank.yaml", "planar_3rpr.yaml",
             "hyperstatic_parallelogram.yaml", "stewart.yaml"]
    out: list[tuple[str, object]] = [(s, SPECS / s) for s in specs]
    out.append(("stewart (tests)", M.stewart()))
    for spec, link in (("puma560_standard_rad.yaml", 6), ("puma560_modified_deg.yaml", 6), ("puma560_urdf.yaml", "tool")):
        for kind in ("complete", "revolute", "prismatic", "spherical"):
            out.append((f"{spec} + {kind}", _arm_pair(spec, kind, link)))
    return out


CLOSED = _closed_chains()


@pytest.mark.parametrize("name, mech", CLOSED, ids=[n for n, _ in CLOSED])
def test_the_frames_entry_by_entry_are_the_stacked_4x4_frames(name, mech):
    """At random configurations, every link frame, joint origin and axis and contact frame of
    :class:`Chains` against :meth:`Structure.frames` (the 4x4 transforms of ``manip analyze``),
    and ``J``, ``G`` of :func:`constraint_at` against :func:`constraint` of those frames."""
    st = manipcli.load(mech).kinematics.structure
    rng = np.random.default_rng(3)
    Q = st.q0[None] + rng.uniform(-1.0, 1.0, (6, len(st.q0)))
    ref = st.frames(Q)
    chains = Chains(st)
    origins, axes, C, Z, X = chains.frames(Q)
    for got, want in ((origins, ref.origins), (axes, ref.axes), (C, ref.points), (Z, ref.z), (X, ref.x)):
        assert_allclose(got, want, atol=1e-13)
    groups = chains.evaluate(Q.T.copy())
    for i, links in enumerate(ref.links):
        g, row = chains.place[i]
        for k in range(links.shape[1]):
            R = np.stack([np.broadcast_to(pick(e, row), (6,)) for e in groups[g].rotations[k]], axis=1).reshape(6, 3, 3)
            t = np.stack([np.broadcast_to(pick(e, row), (6,)) for e in groups[g].positions[k]], axis=1)
            assert_allclose(R, links[:, k, :3, :3], atol=1e-13)
            assert_allclose(t, links[:, k, :3, 3], atol=1e-13)
    P = st.p0[None] + rng.uniform(-0.2, 0.2, (6, 3)) * (0 if st.planar else 1)
    J_a, J_p, G, offset = constraint_at(st, Q, P)
    centre, _ = internal_reference(st, ref)
    con = constraint(st, ref, centre)
    assert_allclose(J_a, con.J[:, :, st.actuated], atol=1e-12)
    assert_allclose(J_p, con.J[:, :, ~st.actuated], atol=1e-12)
    assert_allclose(G, con.G, atol=1e-12)
    assert_allclose(offset, P - centre, atol=1e-13)


def _fd_jacobian(cl: Closure, Q, P, R, h: float = 1e-6) -> np.ndarray:
    """Central differences of the closure's residual along each unknown, the unknowns moved as
    its steps move them (joints added to, the point moved, the object turned on the left)."""
    n = len(cl.col_scale)
    b = Q.shape[1]
    cols = []
    for k in range(n):
        dx = np.zeros((n, b))
        dx[k] = h
        plus = cl._evaluate(*cl._advance(Q, P, R, dx), jacobian=False)[0]
        minus = cl._evaluate(*cl._advance(Q, P, R, -dx), jacobian=False)[0]
        cols.append((plus - minus) / (2 * h))
    return np.stack(cols, axis=1)


@pytest.mark.parametrize("name, mech", CLOSED, ids=[n for n, _ in CLOSED])
def test_the_jacobian_is_the_derivative_of_the_residual_at_closed_configurations(name, mech):
    """Where the chains close (the file's configuration, and configurations the closure closed
    from a perturbed start), the Jacobian entry by entry equals finite differences of the
    residual (the residual's Jacobian is exactly ``[J -G^T]`` where it vanishes)."""
    st = manipcli.load(mech).kinematics.structure
    free = ~st.actuated if (~st.actuated).any() else np.ones(len(st.q0), dtype=bool)
    if name.startswith("puma"):  # arm b's joints solved, arm a's held
        free = np.array([n.startswith("b") for n in st.joint_names])
    cl = Closure(st, free, length_scale=1.3)
    rng = np.random.default_rng(11)
    start = st.q0[None] + np.zeros((4, len(st.q0)))
    start[1:, free] += rng.uniform(-0.02, 0.02, (3, int(free.sum())))
    sol = cl.solve(cl.initial(start))
    assert (sol.status == STATUS_OK).all() and (sol.residual < 1e-10).all()
    Q, P, R = cl._entries(sol.state)
    r, A = cl._evaluate(Q, P, R)
    assert np.abs(r).max() < 1e-10
    fd = _fd_jacobian(cl, Q, P, R)
    assert A.shape == fd.shape
    # A revolute (prismatic) contact leaves the turn about (the slide along) its axis free: away
    # from the file's configuration that part of the relative displacement is not zero, and the
    # derivative of the selected rows then has a term from their turning with the object, which
    # the Gauss-Newton Jacobian [J -G^T] leaves out; there it is compared with the analysis's.
    exact = slice(None) if all(c.type in ("complete", "spherical") for c in st.contacts) else slice(0, 1)
    assert np.abs(A - fd)[:, :, exact].max() <= 1e-7 * max(1.0, np.abs(A).max()), name


@pytest.mark.parametrize("name, mech", CLOSED, ids=[n for n, _ in CLOSED])
def test_the_held_joints_turns_worked_out_once_give_the_same_residual_and_jacobian(name, mech):
    """The cosines and sines of the held joints, worked out once for a stack
    (:meth:`Chains.held_turns`) and picked out for some of its points, give the very numbers of
    the residual and Jacobian worked out afresh at those points."""
    st = manipcli.load(mech).kinematics.structure
    rng = np.random.default_rng(7)
    free = rng.uniform(size=len(st.q0)) < 0.5
    cl = Closure(st, free, length_scale=0.9)
    Q, P, R = cl._entries(cl.initial(st.q0[None] + rng.uniform(-0.3, 0.3, (6, len(st.q0)))))
    turns = cl.chains.held_turns(Q, cl.free)
    at = np.array([0, 2, 5])
    some = {k: (np.take(c, at, axis=-1), np.take(s, at, axis=-1)) for k, (c, s) in turns.items()}
    Qa, Pa, Ra = Q[:, at], P[:, at], [x if type(x) is float else x[at] for x in R]
    for got, want in zip(cl._evaluate(Qa, Pa, Ra, turns=some), cl._evaluate(Qa, Pa, Ra), strict=True):
        assert got.tobytes() == want.tobytes(), name


def _object_axes(cl: Closure, st, R: np.ndarray) -> np.ndarray:
    """Each contact's axis as the object carries it, (b, n, 3) (0 where it has none)."""
    Z = np.zeros((R.shape[0], len(st.contacts), 3))
    for i, c in enumerate(st.contacts):
        if c.z is not None:
            Z[:, i] = R @ cl.R_obj[i] @ c.z
    return Z


@pytest.mark.parametrize("name, mech", CLOSED, ids=[n for n, _ in CLOSED])
def test_the_jacobian_is_the_analysis_constraint_at_any_configuration(name, mech):
    """At random configurations that do not close, the Jacobian entry by entry against
    ``[J -G^T]`` assembled by :func:`constraint` from the 4x4 frames (the analysis's code), with
    the object's side of each contact's axis, on the unknowns, scaled."""
    st = manipcli.load(mech).kinematics.structure
    rng = np.random.default_rng(5)
    free = rng.uniform(size=len(st.q0)) < 0.6
    cl = Closure(st, free, length_scale=0.7)
    b = 5
    Q = st.q0[None] + rng.uniform(-0.4, 0.4, (b, len(st.q0)))
    state = cl.initial(Q)
    state.P += rng.uniform(-0.1, 0.1, (b, 3)) * ([1, 1, 0] if st.planar else 1)
    w = rng.uniform(-0.3, 0.3, (b, 3)) * ([0, 0, 1] if st.planar else 1)
    from manipcli.closure import exp_rotation

    state.R[:] = exp_rotation(w)
    _, A = cl._evaluate(*cl._entries(state))
    con = constraint(st, st.frames(Q), state.P, z=_object_axes(cl, st, state.R))
    want = np.concatenate([con.J[:, :, free], -np.swapaxes(con.G, 1, 2)], axis=2)
    want = cl.row_scale[None, :, None] * want * cl.col_scale[None, None, :]
    assert_allclose(np.moveaxis(A, 2, 0), want, atol=1e-12)


@pytest.mark.parametrize(
    "spec, vary, solve",
    [
        ("slider_crank.yaml", None, None),
        ("planar_3rpr.yaml", None, None),
        (("puma560_modified_deg.yaml", "prismatic", 6), [Vary("aq1", 15.0, 25.0, 4), Vary("aq2", -45.0, -35.0, 3)], "b"),
        (("puma560_urdf.yaml", "revolute", "tool"), [Vary("aq1", 0.30, 0.40, 4), Vary("aq3", 0.50, 0.55, 3)], "b"),
    ],
)
def test_the_csv_rows_of_prismatic_modified_and_urdf_chains_equal_analyze(tmp_path, spec, vary, solve):
    """Each CSV row's eigenvalues against ``manipcli.analyze`` of the row's configuration as a
    file, to 1e-12 of the index's largest eigenvalue: planar chains with prismatic joints and
    contacts, and pairs of arms (modified DH, URDF form) with a prismatic or revolute contact."""
    if isinstance(spec, tuple):
        mech = _arm_pair(*spec)
        path = tmp_path / "pair.yaml"
        path.write_text(yaml.safe_dump(mech, sort_keys=False), encoding="utf-8")
    else:
        path = SPECS / spec
        mech = yaml.safe_load(path.read_text(encoding="utf-8"))
    loaded = manipcli.load(path)
    st = loaded.kinematics.structure
    if vary is None:
        j = int(np.nonzero(st.actuated)[0][0])
        scale = 1.0 if st.prismatic[j] else 1.0 / loaded.mechanism.angle_scale
        q = st.q0[j] * scale
        vary = [Vary(st.joint_names[j], q - 0.1 * abs(scale), q + 0.1 * abs(scale), 7)]
    solve_names = [n for n in st.joint_names if solve and n.startswith(solve)]
    assert_csv_rows_equal_analyze(mech, Sweep(loaded, vary, solve=solve_names))
