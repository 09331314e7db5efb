"""What limits the optimum: the bounds that bind, their multipliers, and re-optimizations.

Beyond the thesis, which reports no multipliers. At a push-off optimum (a
:class:`~vaultlib.optimize.problem.PushoffResult` or a
:class:`~vaultlib.optimize.multistart.MultistartResult`) the point is first polished by one
warm-started local search (:func:`vaultlib.optimize.local.solve_local`); the first-order
conditions of the smooth problem of :mod:`vaultlib.optimize.local` (the epigraph of the
penalties: variables z and s) then give a multiplier for every active constraint
(:func:`vaultlib.optimize.kkt.kkt_multipliers`). They are gathered into *limits*, each a
bound a reader can name:

* a Table IV.4 row (one quantity of one coordinate, min or max: the four constraint times
  share it, so its multiplier is the sum of theirs);
* a Table IV.5 coefficient bound or the contact-time range;
* the edge of a penalty band of eq 34 (V_v, V_h, D, AM): relaxing it by delta lowers that
  penalty's excess by delta, and the multiplier is 2 x the excess.

Multipliers are converted to units of J per unit of the bound (J's reward is metres of height
plus distance beyond the judges' minima, so 0.01 of J is a centimetre of height plus distance,
net of penalties). Each limit's predicted gain for a relaxation by ``step`` of its width
(:data:`STEP`, 1 %) is multiplier x delta. With ``verify=True`` the top limits are relaxed
by that delta and the problem re-optimized from the polished point; the gain obtained, and
the change of postflight height and distance, are reported beside the prediction, with
``active_set_changed`` where the set of active limits is not the same at the new optimum
(there, and at degenerate points, the multiplier is only a slope at delta = 0).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from vaultlib.optimize import kkt, penalties, ritz
from vaultlib.optimize.implicit import FRACTIONS
from vaultlib.optimize.local import SmoothProblem, smooth_problem, solve_local
from vaultlib.optimize.objective import PushoffInputs
from vaultlib.optimize.problem import FD_STEP

__all__ = ["STEP", "TOP", "AGREE_RTOL", "active_limits", "limiting_constraints", "polished_point"]

STEP = 0.01  # relaxation step: this fraction of the bound's width (max - min)
TOP = 5  # limits verified by re-optimization
AGREE_RTOL = 0.2  # predicted and verified gains "agree" within 20 % of the verified gain
ACTIVE_TOL = 1e-3  # active: within 0.1 % of the bound's width (SLSQP can stop 1e-4 short)
ACTIVE_MARGIN = 1e-9  # a row this close to ACTIVE_TOL is neither: round-off would decide
MIN_GAIN = 1e-4  # J (0.01 cm): a limit whose relaxation by STEP predicts less does not bind
POLISH_ROUNDS = 4  # local searches at most, each from where the last ended
POLISH_TOL = 1e-7  # J: polishing stops once a search gains less than this
MAXITER = 100  # iterations per stage of the polishing and verifying searches
COORDS = ("wrist's horizontal position", "wrist height", "forearm angle", "elbow angle",
          "shoulder angle", "hip angle", "knee angle")  # fmt: skip
JOINTS = ("wrist", "wrist", "forearm", "elbow", "shoulder", "hip", "knee")
UNITS = {"position": ("m", "rad"), "velocity": ("m/s", "rad/s"),
         "acceleration": ("m/s^2", "rad/s^2")}  # fmt: skip
TARGETS = {  # the coach's words for relaxing a Table IV.4 row, by (kind, coordinate)
    ("position", 0): "hand placement", ("position", 1): "arm extension",
    ("position", 2): "body lean over the hands", ("position", 3): "straight arms (form)",
    ("position", 4): "shoulder flexibility", ("position", 5): "hip flexibility",
    ("position", 6): "straight legs (form)", ("velocity", 0): "hand travel speed",
    ("velocity", 1): "push speed", ("velocity", 2): "rotation speed over the hands",
}  # fmt: skip
BANDS = (("vertical take-off velocity", "m/s", "eqs 27-29, VYLB / VYUB"),
         ("horizontal take-off velocity", "m/s", "eq 30, Dillman et al. (1985)"),
         ("postflight distance", "m", "eq 31, Dillman et al. (1985)"),
         ("postflight angular momentum", "kg m^2/s", "eq 32, Table IV.6 AM_l / AM_u"))  # fmt: skip
PHASES = {0.25: "a quarter into the contact", 0.5: "mid-contact",
          0.75: "three quarters into the contact", 1.0: "at take-off"}  # fmt: skip


def _target(kind: str, c: int) -> str:
    return TARGETS.get((kind, c), f"{JOINTS[c]} {'speed' if kind == 'velocity' else 'power'}")


@dataclass(frozen=True, eq=False)
class _ShiftedBands:
    """A SmoothProblem whose band edges are moved outward by ``shift`` (8,) (excess - shift)."""

    base: SmoothProblem
    shift: np.ndarray

    def __getattr__(self, name):
        return getattr(self.base, name)

    def reward_and_excess(self, z):
        r, ex = self.base.reward_and_excess(z)
        return r, ex - self.shift

    def value(self, z):
        return _value(self, z)


def _value(p, z) -> float:
    """Eq 34 (or the penalties) at z (43,), written as reward + sum max(0, excess)^2."""
    r, ex = p.reward_and_excess(np.atleast_2d(z))
    return float(r[0] + np.sum(np.maximum(ex[0], 0.0) ** 2))


def _gradients(p, z, h: float = FD_STEP):
    """Reward and excess (8,) at z with their gradients (43,), (8, 43): central differences,
    one-sided at a box edge (the stencil must stay inside [0, 1])."""
    n = len(z)
    lo = np.where(z - h < 0.0, 0.0, -h)
    hi = np.where(z + h > 1.0, 0.0, h)
    zs = np.vstack([z[None], z + np.diag(hi), z + np.diag(lo)])
    r, ex = p.reward_and_excess(zs)
    width = hi - lo
    dr = (r[1 : n + 1] - r[n + 1 :]) / width
    dex = ((ex[1 : n + 1] - ex[n + 1 :]) / width[:, None]).T
    return r[0], ex[0], dr, dex


def _rows(p, z):
    """Constraint values (m,) at z: implicit (168, in range units), z >= 0, 1 - z >= 0 (43
    each), then the band excesses negated (8: > 0 inside a band, active at or beyond it).

    Raises ValueError if a row lies within :data:`ACTIVE_MARGIN` of :data:`ACTIVE_TOL`: whether
    it is active (a word of the limits' table) would then be round-off's choice.
    """
    ex = p.reward_and_excess(z[None])[1][0]
    values = np.concatenate([p.constraints(z), z, 1.0 - z, -ex])
    close = np.flatnonzero(np.abs(values - ACTIVE_TOL) < ACTIVE_MARGIN)
    if close.size:
        keys = _keys(len(p.row_scale))
        raise ValueError(f"limits: rows {[keys[i] for i in close]} lie within {ACTIVE_MARGIN:g} "
                         f"of the activity threshold {ACTIVE_TOL:g}: active or not is "
                         "round-off's choice")  # fmt: skip
    return values


def _keys(n_implicit: int) -> list:
    """The limit each row of :func:`_rows` belongs to."""
    keys = []
    for i in range(n_implicit):
        side, rem = divmod(i, n_implicit // 2)
        kind, rest = divmod(rem, ritz.N_COORDS * len(FRACTIONS))
        keys.append(("implicit", kind, rest // len(FRACTIONS), side))
    keys += [("box", k, 0) for k in range(ritz.N_VARS)]
    keys += [("box", k, 1) for k in range(ritz.N_VARS)]
    return keys + [("band", j // 2, j % 2) for j in range(8)]


def _multipliers(p, z):
    """(values, multipliers (m,), KKT residual) at z, for the rows of :func:`_rows`.

    The penalties are eliminated: the objective is f(z) = reward + sum max(0, e)^2 and the
    KKT conditions are solved over the implicit and box constraints; a band crossed by
    e > 0 costs 2 e of J per unit its edge is moved (the derivative of e^2), inside 0.
    """
    _, ex, dr, dex = _gradients(p, z)
    e = np.maximum(ex, 0.0)
    n = len(z)
    jac = np.vstack([p.jacobian(z), np.eye(n), -np.eye(n)])
    values = _rows(p, z)
    m = kkt.kkt_multipliers(dr + 2 * e @ dex, jac, values[: len(jac)], tol=ACTIVE_TOL)
    return values, np.concatenate([m.values, 2 * e]), m.residual


def _describe(key, p, inputs) -> dict:
    """Reader's name, table row, unit, width and training target of a limit."""
    b = p.bounds
    if key[0] == "implicit":
        _, k, c, side = key
        kind = ("position", "velocity", "acceleration")[k]
        quantity = COORDS[c] if kind == "position" else f"{JOINTS[c]} {kind}"
        unit = UNITS[kind][0 if c < 2 else 1]
        word = "max" if side else "min"
        return dict(
            constraint=f"{quantity} {'<=' if side else '>='} {word}",
            table=f"Table IV.4, {kind} x{c + 1} {word}",
            unit=unit,
            width=float(b.upper[k, c] - b.lower[k, c]),
            target=_target(kind, c),
        )
    if key[0] == "band":
        _, j, side = key
        name, unit, where = BANDS[j]
        lows = (penalties.VV_RANGE[0], penalties.VH_RANGE[0], penalties.DST_RANGE[0],
                inputs.am_l)  # fmt: skip
        highs = (penalties.VV_RANGE[1], penalties.VH_RANGE[1], penalties.DST_RANGE[1],
                 inputs.am_u)  # fmt: skip
        return dict(constraint=f"{name} {'above' if side else 'below'} its penalty band",
                    table=where, unit=unit, width=float(highs[j] - lows[j]),
                    target=f"{name} band (objective)")  # fmt: skip
    _, v, side = key
    word = "max" if side else "min"
    width = float(p.scaling.width[v])
    if v == ritz.N_VARS - 1:
        return dict(constraint=f"contact time <= {word}" if side else f"contact time >= {word}",
                    table=f"Table IV.4, t_c {word}", unit="s", width=width,
                    target="push duration" if side else "quicker push")  # fmt: skip
    c, a = divmod(v, ritz.DEGREE + 1)
    return dict(constraint=f"{COORDS[c]}, polynomial a{a} {'<=' if side else '>='} {word}",
                table=f"Table IV.5, x{c + 1} a{a} {word}", unit=f"x{c + 1} a{a}",
                width=width, target=f"{JOINTS[c]} pattern of the trials")  # fmt: skip


def _problem(result) -> tuple[SmoothProblem, np.ndarray]:
    """The smooth problem of a result (its own: body, bounds, inputs) and its point x."""
    if hasattr(result, "best") and hasattr(result, "smooth"):  # a MultistartResult
        return result.smooth, np.asarray(result.best.x, dtype=float)
    pp = getattr(result, "problem", None)
    if pp is None:
        raise ValueError("limits: the result carries no problem (a PushoffResult or a "
                         "MultistartResult of vaultlib.optimize)")  # fmt: skip
    return pp.smooth(), np.asarray(result.x, dtype=float)


def _table(p, z, *, step: float) -> tuple[pd.DataFrame, float]:
    values, lam, residual = _multipliers(p, z)
    width = p.scaling.width
    keys = _keys(len(p.row_scale))
    per_unit = lam.copy()
    n_g, nz = len(p.row_scale), len(width)
    per_unit[:n_g] *= p.row_scale  # per range -> per unit of the bound
    per_unit[n_g : n_g + 2 * nz] /= np.concatenate([width, width])  # per z -> per unit of x
    rows: dict = {}
    for i, key in enumerate(keys):
        if values[i] > ACTIVE_TOL:
            continue
        row = rows.setdefault(key, {"multiplier": 0.0, "phases": []})
        row["multiplier"] += per_unit[i]
        if key[0] == "implicit":
            row["phases"].append(PHASES[float(FRACTIONS[i % len(FRACTIONS)])])
    inputs = PushoffInputs.thesis() if p.inputs is None else p.inputs
    out = []
    for key, row in rows.items():
        d = _describe(key, p, inputs)
        phase = ", ".join(row["phases"]) if row["phases"] else "whole contact"
        delta = step * d.pop("width")
        gain = row["multiplier"] * delta
        out.append(
            d
            | {
                "phase": phase,
                "multiplier": row["multiplier"],
                "step": delta,
                "predicted_gain": gain,
                "predicted_gain_cm": 100 * gain,
                "key": key,
            }
        )
    table = pd.DataFrame(out, columns=["constraint", "table", "phase", "unit", "target",
                                       "multiplier", "step", "predicted_gain",
                                       "predicted_gain_cm", "key"])  # fmt: skip
    return table.sort_values("predicted_gain", ascending=False, ignore_index=True), residual


def _active(p, z) -> set:
    """The limits active at z (any of their rows within ACTIVE_TOL)."""
    values = _rows(p, z)
    return {k for k, v in zip(_keys(len(p.row_scale)), values, strict=True) if v <= ACTIVE_TOL}


def _relaxed(p: SmoothProblem, key, delta: float):
    """The problem with one limit moved outward by delta (its own units)."""
    if key[0] == "band":
        shift = np.zeros(8)
        shift[2 * key[1] + key[2]] = delta
        return _ShiftedBands(p, shift)
    b = p.bounds
    if key[0] == "implicit":
        _, k, c, side = key
        lo, hi = b.lower.copy(), b.upper.copy()
        (hi if side else lo)[k, c] += delta if side else -delta
        new = replace(b, lower=lo, upper=hi)
    elif key[1] == ritz.N_VARS - 1:
        t = list(b.t_c)
        t[key[2]] += delta if key[2] else -delta
        new = replace(b, t_c=tuple(t))
    else:
        c, a = divmod(key[1], ritz.DEGREE + 1)
        lo, hi = b.coef_lower.copy(), b.coef_upper.copy()
        (hi if key[2] else lo)[c, a] += delta if key[2] else -delta
        new = replace(b, coef_lower=lo, coef_upper=hi)
    return smooth_problem(new, formulation=p.formulation, objective=p.objective,
                          inputs=p.inputs, body=p.body)  # fmt: skip


def _polish(result, maxiter):
    """The problem and the point: local searches from the result's point until one gains
    less than :data:`POLISH_TOL` (at most :data:`POLISH_ROUNDS`). A search that gains less
    leaves the point where it was, so a point already polished is its own polish (the same
    on every machine: the search's own path, which is not, is not taken)."""
    p, x = _problem(result)
    z = np.clip(p.scaling.to_z(x), 0.0, 1.0)
    f = _value(p, z)
    for _ in range(POLISH_ROUNDS):
        run = solve_local(p, z, maxiter=maxiter)
        if f - run.fun < POLISH_TOL:
            break
        z, f = run.z, run.fun
    return p, z


def polished_point(result, *, maxiter: int = MAXITER) -> tuple[SmoothProblem, np.ndarray]:
    """The problem of a :class:`~vaultlib.optimize.multistart.MultistartResult` and its best
    point polished as :func:`limiting_constraints` polishes it (scaled variables z, (43,))."""
    return _polish(result, maxiter)


def active_limits(result, *, step: float = STEP, maxiter: int = MAXITER) -> pd.DataFrame:
    """Every limit active at the (polished) optimum, with its multiplier; no re-optimization.

    Parameters as in :func:`limiting_constraints`. Returns its columns up to
    ``predicted_gain_cm``, sorted by predicted gain, with ``attrs["kkt_residual"]``.
    """
    p, z = _polish(result, maxiter)
    table, residual = _table(p, z, step=step)
    table = table.drop(columns="key")
    table.attrs["kkt_residual"] = residual
    return table


def limiting_constraints(result, *, top: int = TOP, verify: bool = True, step: float = STEP,
                         maxiter: int = MAXITER) -> pd.DataFrame:  # fmt: skip
    """The limits that hold the optimum back: multipliers, predicted and verified gains.

    Parameters
    ----------
    result : PushoffResult or MultistartResult
        An optimum of the push-off; its ``problem`` (body, bounds, inputs) is the one analysed.
    top : int, keyword-only
        Limits reported: those with the largest predicted gain (multiplier > 0).
    verify : bool, keyword-only
        Re-optimize each with its limit relaxed by ``step`` of its width (warm start).
    step : float, keyword-only
        Relaxation as a fraction of the bound's width (max - min), > 0.
    maxiter : int, keyword-only
        Iterations per stage of the polishing and verifying searches.

    Returns
    -------
    pandas.DataFrame
        One row a limit: ``constraint`` (the reader's words), ``table`` (thesis table and
        row, or equation), ``phase`` (constraint times active), ``unit`` (of the bound),
        ``target`` (the coach's words), ``multiplier`` (J per unit), ``step`` (delta, in the
        unit), ``predicted_gain`` (J) and ``predicted_gain_cm`` (cm of height plus distance);
        with ``verify``: ``verified_gain`` (J), ``verified_gain_cm``,
        ``verified_gain_height_cm``, ``verified_gain_distance_cm`` (change of postflight CM
        height and distance), ``agree`` (within :data:`AGREE_RTOL`) and
        ``active_set_changed``; sorted by verified gain. ``attrs``: ``kkt_residual``,
        ``base_j`` (J at the polished point), ``step``.
    """
    if not step > 0:
        raise ValueError(f"step: must be > 0, got {step!r}")
    p, z = _polish(result, maxiter)
    table, residual = _table(p, z, step=step)
    table = table[table["predicted_gain"] >= MIN_GAIN].head(int(top)).reset_index(drop=True)
    base_j = _value(p, z)
    attrs = {"kkt_residual": residual, "base_j": base_j, "step": step}
    if verify:
        base_keys, base_t = _active(p, z), p.terms(z)
        extra = []
        for key, delta in zip(table["key"], table["step"], strict=True):
            q = _relaxed(p, key, delta)
            z0 = np.clip(q.scaling.to_z(p.point(z)), 0.0, 1.0)
            zr = solve_local(q, z0, maxiter=maxiter).z
            t, gain = q.terms(zr), base_j - _value(q, zr)
            changed = _active(q, zr) != base_keys
            extra.append({"verified_gain": gain, "verified_gain_cm": 100 * gain,
                          "verified_gain_height_cm": 100 * (t.height - base_t.height),
                          "verified_gain_distance_cm": 100 * (t.distance - base_t.distance),
                          "active_set_changed": changed})  # fmt: skip
        cols = ["verified_gain", "verified_gain_cm", "verified_gain_height_cm",
                "verified_gain_distance_cm", "active_set_changed"]  # fmt: skip
        table = pd.concat([table, pd.DataFrame(extra, columns=cols)], axis=1)
        diff = (table["verified_gain"] - table["predicted_gain"]).abs()
        table["agree"] = diff <= AGREE_RTOL * table["verified_gain"].abs()
        table = table.sort_values("verified_gain", ascending=False, ignore_index=True)
    table = table.drop(columns="key")
    table.attrs.update(attrs)
    return table
