"""Closing the chains: the joints and object pose that satisfy every bilateral contact.

From the file's configuration the relative pose of each bilateral contact (``complete``,
``revolute``, ``prismatic``, ``spherical``) is kept fixed. For new values of some joints, a damped
Gauss-Newton (Levenberg-Marquardt) iteration on stacks of configurations solves the other joints
and the object pose. The residual of contact ``i`` is its selector rows (Tables 1-2) applied to
the relative displacement ``[c_link - c_object; log(R_link R_object^T)]``, so the Jacobian of
the residual is exactly ``[J  -G^T]`` of the analysis, restricted to the unknowns.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import constraint
from .errors import AnalysisError
from .kinematics import Frames, Structure
from .selectors import selector_rows

BILATERAL = ("complete", "revolute", "prismatic", "spherical")
STATUS_OK, STATUS_UNREACHABLE, STATUS_NO_CONVERGENCE = "ok", "unreachable", "no_convergence"
STATUS_OTHER_MODE = "other_mode"
"""Closed, but only on another assembly mode than the file's (from every neighbour tried)."""


def log_rotation(R: np.ndarray) -> np.ndarray:
    """Rotation vectors of rotation matrices (b, 3, 3) -> (b, 3), accurate near the identity."""
    skew = 0.5 * np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], axis=1)
    sin = np.linalg.norm(skew, axis=1)
    cos = 0.5 * (np.trace(R, axis1=1, axis2=2) - 1.0)
    angle = np.arctan2(sin, cos)
    with np.errstate(invalid="ignore", divide="ignore"):
        factor = np.where(sin > 1e-12, angle / sin, 1.0 + sin**2 / 6.0)
    return skew * factor[:, None]


def exp_rotation(w: np.ndarray) -> np.ndarray:
    """Rotation matrices of rotation vectors (b, 3) -> (b, 3, 3) (Rodrigues)."""
    angle = np.linalg.norm(w, axis=1)
    K = np.zeros((w.shape[0], 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 0] = -w[:, 2], w[:, 1], w[:, 2]
    K[:, 1, 2], K[:, 2, 0], K[:, 2, 1] = -w[:, 0], -w[:, 1], w[:, 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(angle > 1e-12, np.sin(angle) / angle, 1.0 - angle**2 / 6.0)
        b = np.where(angle > 1e-12, (1.0 - np.cos(angle)) / angle**2, 0.5 - angle**2 / 24.0)
    return np.eye(3) + a[:, None, None] * K + b[:, None, None] * (K @ K)


@dataclass
class State:
    """Configurations of a stack: joint variables (b, q), reference points (b, 3), object
    orientations (b, 3, 3) relative to the file's."""

    Q: np.ndarray
    P: np.ndarray
    R: np.ndarray

    def take(self, idx: np.ndarray) -> State:
        return State(self.Q[idx].copy(), self.P[idx].copy(), self.R[idx].copy())


@dataclass
class Solved:
    state: State
    residual: np.ndarray  # (b,) largest dimensionless residual component
    status: np.ndarray  # (b,) object: STATUS_*
    iterations: np.ndarray  # (b,)
    mode: np.ndarray  # (b,) int: the assembly mode (Closure.mode) at the last Jacobian evaluated: the
    # final state, or one Gauss-Newton step before it where that step closed the chain


def _take_frames(frames: Frames, idx: np.ndarray) -> Frames:
    """The frames of the configurations ``idx`` of a stack."""
    return Frames(
        [links[idx] for links in frames.links], frames.origins[idx], frames.axes[idx], frames.points[idx],
        frames.z[idx], frames.x[idx],
    )


def require_bilateral(structure: Structure) -> None:
    """Raise :class:`AnalysisError` when a contact is not bilateral (its relative pose is not
    fixed, so the closure cannot keep it)."""
    others = sorted({c.type for c in structure.contacts} - set(BILATERAL))
    if others:
        names = [c.name for c in structure.contacts if c.type not in BILATERAL]
        raise AnalysisError(
            "closure needs bilateral contacts (complete, revolute, prismatic, spherical); "
            f"contacts {', '.join(map(repr, names))} are of type {', '.join(others)}, whose relative "
            "pose changes as the mechanism moves"
        )


class Closure:
    """The closure constraints of a mechanism, with the joints in ``free`` as unknowns.

    Parameters
    ----------
    structure : the mechanism's structure.
    free : boolean mask over the joints solved for (the others are held at their given values).
    length_scale : lengths are divided by it in the residual and the step (as in the analysis).
    tol : convergence: largest dimensionless residual component.
    ok_tol : a point counts as closed (status ``ok``) below this residual.
    max_iter : iteration limit.
    """

    def __init__(
        self,
        structure: Structure,
        free: np.ndarray,
        *,
        length_scale: float = 1.0,
        tol: float = 1e-13,
        ok_tol: float = 1e-10,
        max_iter: int = 60,
    ):
        require_bilateral(structure)
        self.structure = structure
        self.free = np.asarray(free, dtype=bool)
        self.ell = float(length_scale)
        self.tol, self.ok_tol, self.max_iter = tol, ok_tol, max_iter
        links, _, _ = structure.link_frames(structure.q0[None])
        # Each contact's frame on the object, in the object frame (origin p0, orientation I).
        self.c_obj = []  # contact point minus p0, object frame
        self.R_obj = []  # orientation of the link at the file's configuration
        for c in structure.contacts:
            T = links[c.limb][0, c.link]
            self.c_obj.append(T[:3, :3] @ c.point + T[:3, 3] - structure.p0)
            self.R_obj.append(T[:3, :3].copy())
        self.planar = structure.planar
        s = 2 if self.planar else 3
        self.s = s
        # Scaling of rows and unknowns (dimensionless, as in the analysis).
        self.col_scale = np.concatenate(
            [np.where(structure.prismatic[self.free], self.ell, 1.0), np.where(np.arange(s + (1 if self.planar else 3)) < s, self.ell, 1.0)]
        )

    def initial(self, Q: np.ndarray) -> State:
        """The file's object pose for each row of ``Q``."""
        b = Q.shape[0]
        return State(Q.copy(), np.broadcast_to(self.structure.p0, (b, 3)).copy(), np.broadcast_to(np.eye(3), (b, 3, 3)).copy())

    def _evaluate(self, st: State, jacobian: bool) -> tuple[np.ndarray, np.ndarray | None]:
        """The scaled residuals (b, rows) of a stack and, with ``jacobian``, their Jacobians."""
        frames, r, Zo = self._residual(st)
        return r, self._jacobian(st.P, frames, Zo) if jacobian else None

    def _residual(self, st: State) -> tuple[Frames, np.ndarray, np.ndarray]:
        """The frames of a stack, its scaled residuals (b, rows), and the object's side of each
        contact's direction (what the Jacobian selects with)."""
        ch = self.structure
        frames = ch.frames(st.Q)
        links, C, Z, X = frames.links, frames.points, frames.z, frames.x
        b = st.Q.shape[0]
        fr, mr, Zo = [], [], np.zeros_like(Z)
        for i, c in enumerate(ch.contacts):
            T = links[c.limb][:, c.link]
            c_o = st.P + st.R @ self.c_obj[i]
            R_l = T[:, :3, :3]
            R_o = st.R @ self.R_obj[i]
            e_p = C[:, i] - c_o
            e_r = log_rotation(R_l @ np.swapaxes(R_o, 1, 2))
            zo = R_o @ c.z if c.z is not None else np.zeros((b, 3))
            Zo[:, i] = zo
            FS, MS = selector_rows(c.type, self.planar, zo, X[:, i])
            if self.planar:
                fr.append(FS @ e_p[:, :2, None])
                mr.append(MS @ e_r[:, 2:, None])
            else:
                fr.append(FS @ e_p[:, :, None])
                mr.append(MS @ e_r[:, :, None])
        r = np.concatenate(fr + mr, axis=1)[:, :, 0] if ch.contacts else np.zeros((b, 0))
        n_force = sum(f.shape[1] for f in fr)
        self._row_scale = np.where(np.arange(r.shape[1]) < n_force, 1.0 / self.ell, 1.0)
        return frames, r * self._row_scale, Zo

    def _jacobian(self, P: np.ndarray, frames: Frames, Zo: np.ndarray) -> np.ndarray:
        """The scaled Jacobians of the residuals on the unknowns, ``[J -G^T]`` restricted to them."""
        con = constraint(self.structure, frames, P, z=Zo)
        A = np.concatenate([con.J[:, :, self.free], -np.swapaxes(con.G, 1, 2)], axis=2)
        return self._row_scale[None, :, None] * A * self.col_scale[None, None, :]

    def mode(self, st: State) -> np.ndarray:
        """The assembly mode of each configuration of a stack, as the sign (+1 or -1) of the
        determinant of the closure's Jacobian on the unknowns, where it is square; 0 where it is
        not square or is singular (the mode cannot be told there). Two configurations on one
        continuous branch between singularities have the same sign."""
        _, A = self._evaluate(st, True)
        assert A is not None
        return self._mode_of(A)

    @staticmethod
    def _mode_of(A: np.ndarray) -> np.ndarray:
        """:meth:`mode` from the closure's Jacobians ``A`` (b, rows, cols)."""
        b, rows, cols = A.shape
        if rows != cols or rows == 0:
            return np.zeros(b, dtype=int)
        sign, logdet = np.linalg.slogdet(A)
        return np.where(np.isfinite(logdet), sign, 0.0).astype(int)

    def _step(self, st: State, dx: np.ndarray) -> State:
        dx = dx * self.col_scale
        nf = int(self.free.sum())
        Q = st.Q.copy()
        Q[:, self.free] += dx[:, :nf]
        if self.planar:
            P = st.P + np.concatenate([dx[:, nf : nf + 2], np.zeros((len(Q), 1))], axis=1)
            w = np.zeros((len(Q), 3))
            w[:, 2] = dx[:, nf + 2]
        else:
            P = st.P + dx[:, nf : nf + 3]
            w = dx[:, nf + 3 : nf + 6]
        return State(Q, P, exp_rotation(w) @ st.R)

    def solve(self, st: State, max_iter: int | None = None) -> Solved:
        """Close every configuration of the stack, starting from ``st`` (changed in place)."""
        b = st.Q.shape[0]
        limit = self.max_iter if max_iter is None else max_iter
        frames, r, Zo = self._residual(st)
        A = self._jacobian(st.P, frames, Zo)
        res = np.abs(r).max(axis=1, initial=0.0)
        mu = np.full(b, 1e-12)
        active = res > self.tol
        iters = np.zeros(b, dtype=int)
        stalled = np.zeros(b, dtype=bool)
        for _ in range(limit):
            idx = np.nonzero(active)[0]
            if len(idx) == 0:
                break
            Ai, ri = A[idx], r[idx]
            AAt = Ai @ np.swapaxes(Ai, 1, 2)
            m = AAt.shape[1]
            lhs = AAt + (mu[idx, None, None] * (1.0 + np.trace(AAt, axis1=1, axis2=2)[:, None, None])) * np.eye(m)
            try:
                y = np.linalg.solve(lhs, ri[:, :, None])
            except np.linalg.LinAlgError:
                y = np.linalg.lstsq(lhs[0], ri[0], rcond=None)[0][None, :, None] if len(idx) == 1 else np.stack(
                    [np.linalg.lstsq(L_, r_, rcond=None)[0] for L_, r_ in zip(lhs, ri, strict=True)]
                )[:, :, None]
            dx = -(np.swapaxes(Ai, 1, 2) @ y)[:, :, 0]
            trial = self._step(st.take(idx), dx)
            frames, r_new, Zo = self._residual(trial)
            res_new = np.abs(r_new).max(axis=1, initial=0.0)
            better = res_new < res[idx]
            # The Jacobian where the next step needs it: not where the step was refused, nor
            # where it closed the chain (the mode is then read one step before the solution).
            need = np.nonzero(better & (res_new > self.tol))[0]
            if len(need) == len(idx):
                A[idx] = self._jacobian(trial.P, frames, Zo)
            elif len(need):
                A[idx[need]] = self._jacobian(trial.P[need], _take_frames(frames, need), Zo[need])
            acc = idx[better]
            st.Q[acc], st.P[acc], st.R[acc] = trial.Q[better], trial.P[better], trial.R[better]
            r[acc], res[acc] = r_new[better], res_new[better]
            iters[idx] += 1
            mu[acc] = np.maximum(mu[acc] * 0.1, 1e-15)
            rej = idx[~better]
            mu[rej] *= 100.0
            stalled[rej] = mu[rej] > 1e4
            # A stationary point of |r|^2 that is not a solution: no step can close the chain.
            far = idx[res[idx] > self.ok_tol]
            if len(far):
                g = np.linalg.norm(np.einsum("bij,bi->bj", A[far], r[far]), axis=1)
                size = np.linalg.norm(A[far], axis=(1, 2)) * np.linalg.norm(r[far], axis=1)
                stalled[far] |= g <= 1e-7 * size
            active = (res > self.tol) & ~stalled
        status = np.where(res <= self.ok_tol, STATUS_OK, STATUS_NO_CONVERGENCE).astype(object)
        # A least-squares minimum that is not a solution: the configuration is out of reach.
        bad = np.nonzero(res > self.ok_tol)[0]
        if len(bad):
            g = np.linalg.norm((np.swapaxes(A[bad], 1, 2) @ r[bad][:, :, None])[:, :, 0], axis=1)
            scale = np.linalg.norm(A[bad], axis=(1, 2)) * np.linalg.norm(r[bad], axis=1)
            # stationary, stalled, or still far from closing after the iterations: out of reach
            out = (g <= 1e-6 * np.maximum(scale, 1e-300)) | stalled[bad] | (res[bad] > 1e-6)
            status[bad[out]] = STATUS_UNREACHABLE
        return Solved(st, res, status, iters, self._mode_of(A))
