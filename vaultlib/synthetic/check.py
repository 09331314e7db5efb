"""What the book shows of the synthetic reconstruction: Table IV.1, somersaults, reaction, noise.

Everything here reads the committed files (:func:`vaultlib.synthetic.load_truth`,
:func:`vaultlib.film.load_trial`) and recomputes with :mod:`vaultlib.kinematics`; nothing is
solved again.
"""

from __future__ import annotations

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
