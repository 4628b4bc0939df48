"""The statistics of an index over a stack of points (:func:`summaries`), and how a sweep
writes one: a CSV cell, a value of strict JSON."""

from __future__ import annotations

import math

import numpy as np
import orjson

from .. import registry

SUMMARY = registry.INDEX_STATISTICS
"""The statistics of an index in every row of a sweep, in column order; :func:`summaries`
defines them."""

INFINITE_TEXT = "inf"
"""How a sweep writes an infinite statistic, in a CSV cell and as a JSON string (strict JSON has
no token for it): ``float("inf")``, numpy and pandas read it back as infinity."""


def summaries(
    lam: np.ndarray,
    zero: int = 0,
    infinite: int = 0,
    lost_zero: int | np.ndarray = 0,
    lost_infinite: int | np.ndarray = 0,
) -> dict[str, np.ndarray]:
    """The statistics of one index over a stack of points: ``min``, ``max``, ``isotropy``, ``volume``.

    The index has ``n = m + infinite`` eigenvalues ``lambda_i`` at each point: the ``m`` finite
    ones in ``lam``, descending, the last ``zero`` of them zero, then ``infinite`` infinite ones
    (the counts, as the analysis gives them, are the same for every point of the stack). The
    ellipsoid of the index has semi-axes ``sigma_i = sqrt(lambda_i)``. Every eigenvalue takes
    part; none is left out:

    - ``min``: the smallest eigenvalue, 0 when one is zero, ``inf`` when all are infinite.
    - ``max``: the largest eigenvalue, ``inf`` when one is infinite.
    - ``isotropy``: ``sigma_min / sigma_max = sqrt(lambda_min / lambda_max)``, in [0, 1], 1 for
      a sphere: the inverse condition number ``1/kappa`` of the ellipsoid (for the unweighted
      kinematic index of a serial arm, ``sigma_min(J) / sigma_max(J)``, the Robotics Toolbox's
      ``invcondition``). It is 0 when an eigenvalue is zero (a flat ellipsoid) or infinite (an
      unbounded one).
    - ``volume``: ``prod_i sigma_i = sqrt(prod_i lambda_i)`` over all ``n`` eigenvalues,
      Yoshikawa's measure ``w = sqrt(det(J J^T))`` in that same case; the ellipsoid's volume is
      ``pi^(n/2) / Gamma(n/2 + 1)`` times it. It is 0 when an eigenvalue is zero, ``inf`` when
      one is infinite.

    A statistic that is not defined is NaN: all four for an index without eigenvalues, the
    isotropy when every eigenvalue is infinite, the volume when one is zero and another
    infinite (the analysis never gives such an index). Where the index's own dimension ``n``
    drops (at a singularity the quotient space it lives on can shrink, as the five-bar's
    kinematic index does at a serial or parallel singularity), these are the statistics of
    the lower-dimensional ellipsoid.

    Parameters
    ----------
    lam : array, shape (k, m), or (m,) for a single point
        Finite eigenvalues, descending, as :attr:`manipcli.analysis.Index.eigenvalues`
        (one point) or :attr:`manipcli.analysis.IndexStack.eigenvalues` (a stack).
    zero, infinite : int
        How many of ``lam`` are zero, and how many infinite eigenvalues the index has besides.
    lost_zero, lost_infinite : int or array of shape (k,)
        Directions lost at each point that went to 0 and to infinity (default none).

    Returns
    -------
    dict
        :data:`SUMMARY` name to an array of shape (k,) (shape () for a 1-D ``lam``).

    Examples
    --------
    Semi-axes 2 and 1; a zero eigenvalue; an infinite one:

    >>> s = summaries(np.array([[4.0, 1.0]]))
    >>> [float(s[k][0]) for k in SUMMARY]
    [1.0, 4.0, 0.5, 2.0]
    >>> s = summaries(np.array([[4.0, 0.0]]), zero=1)
    >>> [float(s[k][0]) for k in SUMMARY]
    [0.0, 4.0, 0.0, 0.0]
    >>> s = summaries(np.array([4.0, 1.0]), infinite=1)
    >>> [float(s[k]) for k in SUMMARY]
    [1.0, inf, 0.0, inf]

    One eigenvalue at a singularity where the regular configurations have two, the lost one
    gone to infinity (the five-bar's kinematic index at its parallel singularity):

    >>> s = summaries(np.array([[0.8324]]), lost_infinite=1)
    >>> [float(s[k][0]) for k in SUMMARY]
    [0.8324, inf, 0.0, inf]
    """
    lam = np.asarray(lam, dtype=float)
    if lam.ndim not in (1, 2):
        raise ValueError(f"eigenvalues of shape {lam.shape}: expected (m,) or (k, m)")
    stack = lam if lam.ndim == 2 else lam[None]
    k, m = stack.shape
    if not 0 <= zero <= m or infinite < 0:
        raise ValueError(f"{zero} zero and {infinite} infinite eigenvalues do not fit {m} finite ones")
    lz = np.broadcast_to(np.asarray(lost_zero, dtype=int), (k,))
    li = np.broadcast_to(np.asarray(lost_infinite, dtype=int), (k,))
    if (lz < 0).any() or (li < 0).any():
        raise ValueError("the counts of lost directions must be 0 or more")
    if zero:
        stack = stack.copy()
        stack[:, m - zero :] = 0.0
    n_zero, n_inf, n_finite = zero + lz, infinite + li, m + lz  # per point, every eigenvalue counted
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        own_lo = stack[:, -1] if m else np.full(k, np.inf)
        own_hi = stack[:, 0] if m else np.full(k, np.nan)
        finite_volume = np.sqrt(stack).prod(axis=1)
        ratio = np.sqrt(own_lo / own_hi)
    lo = np.where(n_finite == 0, np.inf, np.where(n_zero > 0, 0.0, own_lo))
    hi = np.where(n_inf > 0, np.inf, np.where(m > 0, own_hi, 0.0))
    isotropy = np.where(
        (n_finite == 0) & (n_inf > 0), np.nan, np.where((n_zero > 0) | (n_inf > 0), 0.0, ratio)
    )
    volume = np.where(
        (n_zero > 0) & (n_inf > 0), np.nan, np.where(n_inf > 0, np.inf, np.where(n_zero > 0, 0.0, finite_volume))
    )
    out = {"min": lo, "max": hi, "isotropy": isotropy, "volume": volume}
    none = (n_finite + n_inf) == 0  # no ellipsoid at all
    if none.any():
        out = {key: np.where(none, np.nan, v) for key, v in out.items()}
    out = {key: np.asarray(v, dtype=float) for key, v in out.items()}
    if lam.ndim == 1:
        return {key: v[0] for key, v in out.items()}
    return out


def summary_text(x: float) -> str:
    """One statistic as a CSV cell: its shortest round-trip form, ``inf``, or empty when undefined."""
    if math.isnan(x):
        return ""
    return INFINITE_TEXT if math.isinf(x) else orjson.dumps(float(x)).decode()


def summary_json(x: float) -> float | str | None:
    """One statistic as a value of strict JSON: a number, ``"inf"``, or ``null`` when undefined."""
    if math.isnan(x):
        return None
    return INFINITE_TEXT if math.isinf(x) else float(x)

