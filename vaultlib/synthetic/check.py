"""What the book shows of the synthetic reconstruction: Table IV.1, somersaults, reaction, noise.

Everything here reads the committed files (:func:`vaultlib.synthetic.load_truth`,
:func:`vaultlib.film.load_trial`) and recomputes with :mod:`vaultlib.kinematics`; nothing is
solved again.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from vaultlib import film
from vaultlib import kinematics as kin
from vaultlib import postflight as pf
from vaultlib.constants import G
from vaultlib.segments import BodyModel, thesis_body
from vaultlib.synthetic.build import TRIALS, TruthTrial, load_truth, targets
from vaultlib.synthetic.model import centroidal, chain_constants
from vaultlib.synthetic.noise import residual_sign_changes
from vaultlib.synthetic.pushoff import TOLERANCE

if TYPE_CHECKING:
    from vaultlib.optimize.implicit import ProblemBounds

MATCHED = ("THC", "TPSF", "HCMTO", "HVHC", "VVHC", "HVTO", "VVTO", "AHC", "AHD", "AMPF", "AMPSF")
DERIVED = ("DELTA_HVH", "DELTA_VVH", "HCM", "DPSF")


def achieved(truth: TruthTrial, body: BodyModel | None = None) -> dict:
    """Table IV.1's variables computed from a truth motion (SI, rad).

    HCM is the apex of the ballistic CM after take-off, HCMTO + VVTO^2 / 2g, and DPSF the CM's
    horizontal travel over TPSF, HVTO x TPSF: both follow from the take-off state.
    """
    body = thesis_body() if body is None else body
    hc, to, land = (truth.events[k] for k in ("hand_contact", "takeoff", "landing"))
    q, qd = truth.q, truth.qd
    cm, v = kin.center_of_mass(q, body), kin.center_of_mass_velocity(q, qd, body)
    h = kin.angular_momentum(q, qd, body)
    angle = kin.hand_cm_angle(q, body)
    out = {
        "THC": truth.time[to] - truth.time[hc],
        "TPSF": truth.time[land] - truth.time[to],
        "HCMTO": cm[to, 1],
        "HVHC": v[hc, 0],
        "VVHC": v[hc, 1],
        "HVTO": v[to, 0],
        "VVTO": v[to, 1],
        "AHC": angle[hc],
        "AHD": angle[to],
        "AMPF": h[hc],
        "AMPSF": h[to],
    }
    out["DELTA_HVH"] = out["HVTO"] - out["HVHC"]
    out["DELTA_VVH"] = out["VVTO"] - out["VVHC"]
    out["HCM"] = out["HCMTO"] + out["VVTO"] ** 2 / (2 * G)
    out["DPSF"] = cm[land, 0] - cm[to, 0]
    return {k: float(val) for k, val in out.items()}


def table_iv1_check(directory=None) -> pd.DataFrame:
    """Table IV.1 (printed) against the reconstruction, per trial and variable.

    Returns
    -------
    pandas.DataFrame
        Index (trial, variable); columns ``thesis``, ``reconstruction``, ``rel_error``
        (reconstruction / thesis - 1) and ``role``: "matched" (a target, must agree within
        1 %) or "derived" (follows from the matched ones: the velocity changes exactly, HCM and
        DPSF from ballistics, which the printed table does not obey, REPRODUCTION-NOTES §3).
    """
    rows = []
    for name in TRIALS:
        got, want = achieved(load_truth(name, directory)), targets(name)
        for var in MATCHED + DERIVED:
            role = "matched" if var in MATCHED else "derived"
            rows.append((name, var, want[var], got[var], role))
    df = pd.DataFrame(rows, columns=["trial", "variable", "thesis", "reconstruction", "role"])
    df["rel_error"] = df["reconstruction"] / df["thesis"] - 1
    return df.set_index(["trial", "variable"])


def postflight(truth: TruthTrial) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A truth's postflight, take-off to landing (both frames): t (n,) s, q and qdot (n, 7)."""
    rows = slice(truth.events["takeoff"], truth.events["landing"] + 1)
    return truth.time[rows], truth.q[rows], truth.qd[rows]


def somersault_report(directory=None, *, body: BodyModel | None = None) -> pd.DataFrame:
    """Somersaults of each truth's postflight, counted on the trunk and, for comparison, others.

    Returns
    -------
    pandas.DataFrame
        Index trial; the columns of :func:`vaultlib.postflight.somersault_counts`: ``trunk``
        (the count), ``whole body`` (-integral(H / I dt) / 2 pi, the cross-check),
        ``forearm (x3)`` (a comparison only), all in turns (positive forward), and
        ``landing trunk (deg)``, the trunk's angle from the upright vertical at landing.
    """
    body = thesis_body() if body is None else body
    rows = {}
    for name in TRIALS:
        rows[name] = pf.somersault_counts(*postflight(load_truth(name, directory)), body)
    return pd.DataFrame(rows).T


def reaction_force(truth: TruthTrial, *, n: int = 201, body: BodyModel | None = None):
    """The horse's reaction on the hands during contact, on a dense grid.

    Parameters
    ----------
    truth : TruthTrial
    n : int, keyword-only
        Number of instants on [0, THC].
    body : BodyModel, optional, keyword-only

    Returns
    -------
    time : ndarray, shape (n,)
        Time from hand contact (s).
    force : ndarray, shape (n, 2)
        F = M (a_cm + g y) (N): horizontal, vertical.
    offset : ndarray, shape (n,)
        Horizontal distance (m) of the centre of pressure from the wrist, s = (dH/dt -
        (r_w - r_cm) x F) / F_y; NaN where F_y < 1 N (at take-off F = 0).
    """
    body = thesis_body() if body is None else body
    t = np.linspace(0.0, truth.contact.tc, n)
    o = centroidal(*truth.contact.state(t), chain_constants(body))
    fy = o["F"][:, 1]
    offset = np.full(n, np.nan)
    ok = fy > 1.0
    offset[ok] = o["cop_moment"][ok] / fy[ok]
    return t, o["F"], offset


def sign_change_report(directory=None, *, cutoffs=(4.0, 6.0, 8.0)) -> pd.DataFrame:
    """Residual sign changes of each digitized trial's x1 (wrist x) for the thesis's filters.

    Returns
    -------
    pandas.DataFrame
        Index trial; one column a cut-off (Hz), plus ``n_points``. The thesis reports 37, 67
        and 77 for trial 2 (124 points).
    """
    rows = {}
    for name in TRIALS:
        base = directory if directory is not None else film.data_dir()
        trial = film.load_trial(f"{base}/{name}.json")
        counts = residual_sign_changes(trial.joints[:, 0, 0], trial.fps, cutoffs)
        rows[name] = dict(zip([f"{c:g} Hz" for c in cutoffs], counts, strict=True))
        rows[name]["n_points"] = trial.n_frames
    return pd.DataFrame.from_dict(rows, orient="index")


def pushoff_fits(directory=None) -> dict[str, np.ndarray]:
    """Each noise-free trial's push-off fitted as the thesis fitted its film (5th-degree least
    squares per coordinate over the contact, time from hand contact): the 43 variables."""
    from vaultlib.optimize.starts import fit_trial

    truths = film.load_truths(directory)
    return {name: fit_trial(truths[name], cutoff=None) for name in TRIALS}


def _fitted_coefficients(directory) -> tuple[dict[str, np.ndarray], ProblemBounds]:
    """Each trial's fitted coefficients (7, 6), and the thesis's bounds."""
    from vaultlib.optimize import ritz
    from vaultlib.optimize.implicit import ProblemBounds

    fits = pushoff_fits(directory)
    return {n: ritz.unpack(x)[0] for n, x in fits.items()}, ProblemBounds.thesis()


def _outside(coefs, b, tol: float = 0.0) -> np.ndarray:
    """True where a coefficient lies outside Table IV.5's range by more than ``tol`` of its
    width."""
    margin = tol * (b.coef_upper - b.coef_lower)
    return (coefs < b.coef_lower - margin) | (coefs > b.coef_upper + margin)


def table_iv5_check(directory=None, *, tol: float = TOLERANCE) -> pd.DataFrame:
    """Table IV.5 against the range of the reconstruction's fitted push-off coefficients.

    The thesis took "the minimum and maximum values from the trials, for each polynomial
    coefficient" as Table IV.5; here the three noise-free trials are fitted the same way
    (:func:`pushoff_fits`).

    Returns
    -------
    pandas.DataFrame
        Index (coordinate ``x1``..``x7``, coefficient ``a0``..``a5``); columns ``thesis_min``,
        ``thesis_max``, ``trials_min``, ``trials_max`` (over the three trials), ``outside``
        (trials whose coefficient lies outside the thesis's range by more than ``tol`` of its
        width), ``departure``: the larger distance of the trials' range ends from the
        thesis's, in units of the thesis's range width, and ``matched``: ``departure <= tol``
        (both ends reproduced within the tolerance).
    tol : float, keyword-only
        The tolerance, a fraction of each range's width
        (:data:`vaultlib.synthetic.pushoff.TOLERANCE`, the one the reconstruction is built to).
    """
    fitted, b = _fitted_coefficients(directory)
    coefs = np.array(list(fitted.values()))  # (3, 7, 6)
    lo, hi = coefs.min(axis=0), coefs.max(axis=0)
    width = b.coef_upper - b.coef_lower
    outside = _outside(coefs, b, tol).sum(axis=0)
    departure = np.maximum(np.abs(lo - b.coef_lower), np.abs(hi - b.coef_upper)) / width
    index = pd.MultiIndex.from_product(
        [[f"x{i + 1}" for i in range(7)], [f"a{k}" for k in range(6)]],
        names=["coordinate", "coefficient"],
    )
    return pd.DataFrame(
        {
            "thesis_min": b.coef_lower.ravel(),
            "thesis_max": b.coef_upper.ravel(),
            "trials_min": lo.ravel(),
            "trials_max": hi.ravel(),
            "outside": outside.ravel(),
            "departure": departure.ravel(),
            "matched": departure.ravel() <= tol + 1e-9,
        },
        index=index,
    )


def table_iv4_check(directory=None) -> pd.DataFrame:
    """Table IV.4's implicit bounds at the thesis's four instants, on the fitted push-offs.

    Returns
    -------
    pandas.DataFrame
        One row per trial: ``violated`` (of the 168 implicit constraints, eqs 41-43),
        ``worst`` (the largest violation in units of its bound's width, 0 when none) and
        ``t_c`` (s), with ``t_c_inside`` whether the contact time is inside Table IV.4's range.
    """
    from vaultlib.optimize.implicit import ProblemBounds, implicit_constraints

    b = ProblemBounds.thesis()
    width = np.concatenate([(b.upper - b.lower)[..., None].repeat(4, -1).ravel()] * 2)
    rows = {}
    for name, x in pushoff_fits(directory).items():
        g = implicit_constraints(x, b)
        rows[name] = {
            "violated": int((g < 0).sum()),
            "worst": float(max(0.0, (-g / width).max())),
            "t_c": float(x[-1]),
            "t_c_inside": bool(b.t_c[0] - 1e-9 <= x[-1] <= b.t_c[1] + 1e-9),
        }
    return pd.DataFrame(rows).T.astype({"violated": int, "worst": float, "t_c": float})


def coefficients_outside(directory=None, *, tol: float = 0.0) -> pd.Series:
    """Per trial, how many of its 42 fitted push-off coefficients lie outside Table IV.5 (by
    more than ``tol`` of the range's width; 0: at any distance)."""
    fitted, b = _fitted_coefficients(directory)
    return pd.Series({n: int(_outside(c, b, tol).sum()) for n, c in fitted.items()},
                     name="outside")  # fmt: skip


def cop_range(directory=None, *, threshold: float = 0.05, body: BodyModel | None = None):
    """Where the centre of pressure lies on the hand while the hands push.

    Parameters
    ----------
    threshold : float, keyword-only
        The vertical reaction, as a fraction of body weight, above which the centre of
        pressure is counted (as it nears 0 at take-off, the offset is a ratio of small
        numbers).

    Returns
    -------
    pandas.DataFrame
        Index trial; ``min`` and ``max`` (m, from the wrist, forward positive: the fingertips
        are at :data:`vaultlib.synthetic.build.HAND_LENGTH`), ``peak_fy_bw`` (the largest
        vertical reaction in body weights).
    """
    body = thesis_body() if body is None else body
    weight = body.total_mass * G
    rows = {}
    for name in TRIALS:
        _, force, offset = reaction_force(load_truth(name, directory), body=body)
        pushing = force[:, 1] > threshold * weight
        rows[name] = {"min": float(offset[pushing].min()), "max": float(offset[pushing].max()),
                      "peak_fy_bw": float(force[:, 1].max() / weight)}  # fmt: skip
    return pd.DataFrame(rows).T


def contact_angle_reach(*, n_grid: int = 9, body: BodyModel | None = None) -> tuple[float, float]:
    """The hand-to-CM angle (rad) a pose can have at hand contact inside Table IV.5's a0 ranges.

    AHC depends only on the angles x3..x7 at hand contact, which Table IV.5's constant terms
    bound. The extremes over that box: the best of an ``n_grid``**5 grid, polished by a bounded
    quasi-Newton search.

    Returns
    -------
    (low, high) : float
        Table IV.1's AHC of a trial outside it cannot be reproduced by a fit inside IV.5.
    """
    from scipy.optimize import minimize

    from vaultlib.optimize.implicit import ProblemBounds

    body = thesis_body() if body is None else body
    b = ProblemBounds.thesis()
    lo, hi = b.coef_lower[2:, 0], b.coef_upper[2:, 0]
    axes = [np.linspace(a, c, n_grid) for a, c in zip(lo, hi, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 5)

    def angle(x):
        x = np.atleast_2d(x)
        q = np.column_stack([np.zeros((len(x), 2)), x])
        return kin.hand_cm_angle(q, body)

    ends = []
    for sign in (1.0, -1.0):
        x0 = grid[int(np.argmin(sign * angle(grid)))]
        box = list(zip(lo, hi, strict=True))
        res = minimize(lambda x, s=sign: s * float(angle(x)[0]), x0, bounds=box, method="L-BFGS-B")
        ends.append(float(angle(res.x)[0]))
    return ends[0], ends[1]


def hip_height_study(
    directory=None, *, lams=(0.7, 0.8, 0.9, 1.0), delays=(0.0, 0.03, 0.06, 0.09, 0.12),
    body: BodyModel | None = None,
) -> pd.DataFrame:  # fmt: skip
    """The thesis's HCM - HJGD against the postflight's shape, from each trial's take-off.

    The reconstruction tucks at take-off (delay 0) as deeply as 1.5 trunk turns need. Here the
    postflight is flown again from the same take-off state for every tuck depth ``lams`` (of
    :data:`vaultlib.synthetic.build.TUCK`) and every tuck delay ``delays`` (s after take-off):
    does any shape that still turns 1.5 somersaults put the hip's maximum below the CM's peak
    as the thesis's Table IV.1 does (HCM - HJGD = 0.057 to 0.081 m)?

    Returns
    -------
    pandas.DataFrame
        Index (trial, lam, delay); ``turns`` (trunk revolutions over TPSF), ``b`` (HCM - HJGD,
        m, HJGD the highest hip of the postflight) and ``hip_cm`` (the largest hip-to-CM
        distance of the postflight, m).
    """
    from vaultlib.synthetic.build import postflight_motion, trunk_turns

    body = thesis_body() if body is None else body
    rows = []
    for name in TRIALS:
        truth = load_truth(name, directory)
        t, q, qd = postflight(truth)
        takeoff = (q[0], qd[0])
        for lam in lams:
            for delay in delays:
                qq = postflight_motion(takeoff, t - t[0], body, lam=lam, delay=delay, rtol=1e-9)[0]
                cm, hip = kin.center_of_mass(qq, body), kin.q_to_joints(qq, body)[:, 3]
                rows.append((name, lam, delay, trunk_turns(qq), cm[:, 1].max() - hip[:, 1].max(),
                             float(np.hypot(*(hip - cm).T).max())))  # fmt: skip
    df = pd.DataFrame(rows, columns=["trial", "lam", "delay", "turns", "b", "hip_cm"])
    return df.set_index(["trial", "lam", "delay"])
