"""Performance assessment: the 18 variables of Table III.1 from a trial, and what judges see.

Definitions (Gervais 1986, Table III.1 and Fig III.6), with the choices the text leaves open:

* The generalized coordinates are smoothed over the **whole film** with the dual-pass
  Butterworth filter and differentiated by central differences, as the thesis did
  (:func:`vaultlib.smoothing.smooth_trial`, every angle unwrapped); the CM and the angular
  momentum are computed from the smoothed coordinates and the body model.
* "At horse contact" is the row of the ``hand_contact`` event (first frame with the hands on
  the horse); "on leaving" is the row of the ``takeoff`` event (first frame of the postflight).
* THC = (takeoff - hand_contact) / fps and TPSF = (landing - takeoff) / fps.
* HCM is the highest CM height over the postflight rows (:func:`peak_cm_height`); HJGD, the
  judged hip height, is the thesis's "maximum height of hip in postflight", the highest hip
  height over the postflight rows (:func:`judged_hip_height`); b of eq 20 is the mean over
  trials of HCM - HJGD (:func:`cm_hip_offset`), which gives Table IV.6's 0.071 m from Table
  IV.1. The book's earlier reading, the highest hip height while the CM rises
  (:func:`rising_hip_height`), is kept only as a labelled comparison.
  :mod:`vaultlib.optimize.constraints` takes b from these same functions.
* DPSF is the CM's horizontal travel from take-off to landing; DJGD is the CM's horizontal
  position at landing beyond the end of the horse (so DJGD = DPSF - r, r the distance from the
  take-off CM to the end of the horse, as Table IV.7 implies).
* AHC and AHD: angle of the wrist-to-CM line from the negative-x horizontal
  (:func:`vaultlib.kinematics.hand_cm_angle`); AHTO: direction of the take-off CM velocity,
  atan2(VVTO, HVTO).
* AMPF and AMPSF: angular momentum about the CM **averaged** over the preflight rows and over
  the postflight rows (it is conserved in flight, so the mean is the least noisy estimate).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from vaultlib import kinematics
from vaultlib.constants import DISTANCE_REQUIRED, HIP_HEIGHT_REQUIRED
from vaultlib.film import Trial, body_for
from vaultlib.segments import BodyModel
from vaultlib.smoothing import smooth_trial

VARIABLES = (
    "THC", "TPSF", "HCMTO", "HCM", "HJGD", "DPSF", "DJGD", "HVHC", "VVHC", "HVTO", "VVTO",
    "DELTA_HVH", "DELTA_VVH", "AHC", "AHD", "AHTO", "AMPF", "AMPSF",
)  # fmt: skip
UNITS = {
    "THC": "s", "TPSF": "s", "HCMTO": "m", "HCM": "m", "HJGD": "m", "DPSF": "m", "DJGD": "m",
    "HVHC": "m/s", "VVHC": "m/s", "HVTO": "m/s", "VVTO": "m/s", "DELTA_HVH": "m/s",
    "DELTA_VVH": "m/s", "AHC": "rad", "AHD": "rad", "AHTO": "rad", "AMPF": "kg m^2/s",
    "AMPSF": "kg m^2/s",
}  # fmt: skip
HIP = 3  # index of the hip among the joints


@dataclass(frozen=True)
class Smoothed:
    """A trial's smoothed coordinates and the CM, angular momentum and joints that follow.

    The coordinates are those of :func:`vaultlib.smoothing.smooth_trial`.

    Attributes
    ----------
    q, qdot, qddot : ndarray, shape (n, 7)
        Coordinates (m, rad) and their first and second time derivatives.
    cm, cm_velocity : ndarray, shape (n, 2)
        Whole-body CM position (m) and velocity (m/s).
    angular_momentum : ndarray, shape (n,)
        About the CM (kg m^2/s, counter-clockwise positive).
    joints : ndarray, shape (n, 6, 2)
        Joint positions rebuilt from ``q`` with the model's segment lengths (m).
    hand_cm_angle : ndarray, shape (n,)
        Angle of the wrist-to-CM line from the negative-x horizontal (rad).
    """

    q: np.ndarray
    qdot: np.ndarray
    qddot: np.ndarray
    cm: np.ndarray
    cm_velocity: np.ndarray
    angular_momentum: np.ndarray
    joints: np.ndarray
    hand_cm_angle: np.ndarray


def smooth(
    trial: Trial, *, cutoff: float | None = 6.0, body: BodyModel | None = None, order: int = 2
) -> Smoothed:
    """:func:`vaultlib.smoothing.smooth_trial`, then the CM and angular momentum of the body.

    Parameters
    ----------
    trial : Trial
    cutoff : float or None, keyword-only
        Butterworth cut-off (Hz) of the dual pass; ``None`` keeps the raw coordinates (use it
        on noise-free truth).
    body : BodyModel, optional, keyword-only
        Default :func:`vaultlib.film.body_for` (the trial's mass and segment lengths).
    order : int, keyword-only
        Order of each pass (the thesis: 2).
    """
    body = body_for(trial) if body is None else body
    s = smooth_trial(trial, cutoff=cutoff, order=order)
    q, qdot = s.q, s.qdot
    return Smoothed(
        q=q,
        qdot=qdot,
        qddot=s.qddot,
        cm=kinematics.center_of_mass(q, body),
        cm_velocity=kinematics.center_of_mass_velocity(q, qdot, body),
        angular_momentum=kinematics.angular_momentum(q, qdot, body),
        joints=kinematics.q_to_joints(q, body),
        hand_cm_angle=kinematics.hand_cm_angle(q, body),
    )


def contact_time(trial: Trial) -> float:
    """THC: duration of horse contact (s)."""
    return (trial.events["takeoff"] - trial.events["hand_contact"]) / trial.fps


def postflight_time(trial: Trial) -> float:
    """TPSF: duration of the postflight, take-off to landing (s)."""
    return (trial.events["landing"] - trial.events["takeoff"]) / trial.fps


def horse_end_x(trial: Trial) -> float:
    """x of the far end of the horse (m), from the trial's metadata."""
    try:
        return float(trial.meta["horse"]["end_x_m"])
    except (KeyError, TypeError) as err:
        raise ValueError(
            f"trial {trial.name!r}: metadata lacks horse.end_x_m, needed for DJGD"
        ) from err


def _heights(cm_height, hip_height=None):
    cm = np.asarray(cm_height, dtype=float)
    hip = cm if hip_height is None else np.asarray(hip_height, dtype=float)
    if cm.ndim != 1 or len(cm) == 0 or hip.shape != cm.shape:
        raise ValueError(
            f"need CM and hip heights of the same shape (n,), n >= 1; got {cm.shape}, {hip.shape}"
        )
    if not (np.all(np.isfinite(cm)) and np.all(np.isfinite(hip))):
        raise ValueError("the CM and hip heights must be finite")
    return cm, hip


def peak_cm_height(cm_height, /) -> float:
    """HCM: the highest CM height (m) of the postflight rows ``cm_height``, shape (n,)."""
    return float(_heights(cm_height)[0].max())


def judged_hip_height(cm_height, hip_height, /) -> float:
    """HJGD: the highest hip height (m) over the postflight, the thesis's definition.

    Parameters
    ----------
    cm_height, hip_height : array_like, shape (n,)
        CM and hip heights (m) over the postflight rows, take-off first (the CM's heights are
        checked with the hip's, as the other readings need them).

    Notes
    -----
    The thesis's list of variables defines HJGD as the "maximum height of hip in postflight"
    and takes b, the CM-to-hip difference of eq 20, as the mean of HCM - HJGD: its Table IV.1
    gives 0.071 m, its Table IV.6's b, the hip below the CM's peak in all three trials.
    """
    _, hip = _heights(cm_height, hip_height)
    return float(hip.max())


def rising_hip_height(cm_height, hip_height, /) -> float:
    """The highest hip height (m) while the CM rises, from take-off to the CM's peak.

    The book's earlier reading of HJGD, chosen because on its first reconstruction it gave
    the b nearest the thesis's; chapter 1 shows it beside the thesis's definition
    (:func:`judged_hip_height`) as a comparison, and nothing else uses it.
    """
    cm, hip = _heights(cm_height, hip_height)
    return float(hip[: int(np.argmax(cm)) + 1].max())


def cm_hip_offset(hcm, hjgd, /) -> float:
    """b of eq 20 (m): the mean over trials of HCM - HJGD.

    Parameters
    ----------
    hcm, hjgd : array_like, shape (k,)
        Each trial's HCM and HJGD (m), as :func:`peak_cm_height` and :func:`judged_hip_height`
        give them (Table IV.1's rows for the thesis's trials: b = 0.071 m, its Table IV.6).
    """
    a, h = np.asarray(hcm, dtype=float), np.asarray(hjgd, dtype=float)
    if a.ndim != 1 or len(a) == 0 or h.shape != a.shape:
        raise ValueError(
            f"need HCM and HJGD of the same shape (k,), k >= 1; got {a.shape}, {h.shape}"
        )
    return float(np.mean(a - h))


def flight_heights(trial: Trial, s: Smoothed) -> tuple[float, float]:
    """HCM and HJGD (m) of one trial from its smoothed kinematics (:func:`smooth`)."""
    post = slice(trial.events["takeoff"], trial.events["landing"] + 1)
    cm, hip = s.cm[post, 1], s.joints[post, HIP, 1]
    return peak_cm_height(cm), judged_hip_height(cm, hip)


def flight_to_height(trial: Trial, s: Smoothed, height: float) -> tuple[float, float]:
    """Time (s) and CM horizontal travel (m) from take-off until the CM comes down to ``height``.

    The film's flight measured to a chosen CM height, so that two flights are compared between
    the same events and heights: after the CM's peak, the first frame at or below ``height``
    and the one before it, interpolated linearly (at 100 frames/s the CM falls at most ~5 cm
    a frame).

    Parameters
    ----------
    trial : Trial
    s : Smoothed
        Its smoothed kinematics (:func:`smooth`).
    height : float
        CM height (m).

    Raises
    ------
    ValueError
        If the CM never comes down to ``height`` before the landing frame, or the peak is
        below it (naming the trial and both heights).
    """
    to, ld = trial.events["takeoff"], trial.events["landing"]
    y = s.cm[to : ld + 1, 1]
    peak = int(np.argmax(y))
    below = np.flatnonzero(y[peak:] <= height)
    if y[peak] < height or not below.size:
        raise ValueError(
            f"{trial.name}: the CM does not come down to {height:.3f} m in the postflight (peak "
            f"{y[peak]:.3f} m, {y[-1]:.3f} m at the landing frame)"
        )
    k = peak + int(below[0])
    if k == 0:
        return 0.0, 0.0
    w = (y[k - 1] - height) / (y[k - 1] - y[k])  # 0..1 between frames k - 1 and k
    frames = k - 1 + w
    x = s.cm[to + k - 1, 0] + w * (s.cm[to + k, 0] - s.cm[to + k - 1, 0])
    return float(frames / trial.fps), float(x - s.cm[to, 0])


def variables(trial: Trial, s: Smoothed) -> dict[str, float]:
    """All 18 Table III.1 variables of one trial from its smoothed kinematics."""
    hc, to, ld = (trial.events[k] for k in ("hand_contact", "takeoff", "landing"))
    post = slice(to, ld + 1)
    v_hc, v_to = s.cm_velocity[hc], s.cm_velocity[to]
    hcm, hjgd = flight_heights(trial, s)
    out = {
        "THC": contact_time(trial),
        "TPSF": postflight_time(trial),
        "HCMTO": s.cm[to, 1],
        "HCM": hcm,
        "HJGD": hjgd,
        "DPSF": s.cm[ld, 0] - s.cm[to, 0],
        "DJGD": s.cm[ld, 0] - horse_end_x(trial),
        "HVHC": v_hc[0],
        "VVHC": v_hc[1],
        "HVTO": v_to[0],
        "VVTO": v_to[1],
        "DELTA_HVH": v_to[0] - v_hc[0],
        "DELTA_VVH": v_to[1] - v_hc[1],
        "AHC": s.hand_cm_angle[hc],
        "AHD": s.hand_cm_angle[to],
        "AHTO": np.arctan2(v_to[1], v_to[0]),
        "AMPF": s.angular_momentum[: max(hc, 1)].mean() if hc > 0 else np.nan,
        "AMPSF": s.angular_momentum[post].mean(),
    }
    return {k: float(out[k]) for k in VARIABLES}


def assess(trial: Trial, *, cutoff: float | None = 6.0, body: BodyModel | None = None) -> pd.Series:
    """Table III.1's 18 performance variables of a trial.

    Parameters
    ----------
    trial : Trial
        Any trial in the public format (the synthetic ones or the user's own).
    cutoff : float or None, keyword-only
        Butterworth cut-off (Hz); the thesis used 6 Hz. ``None``: no smoothing.
    body : BodyModel, optional, keyword-only

    Returns
    -------
    pandas.Series
        Indexed by variable name (THC ... AMPSF, Delta written DELTA_); units in
        :data:`UNITS`. AMPF is NaN when the film starts at hand contact.
    """
    values = variables(trial, smooth(trial, cutoff=cutoff, body=body))
    return pd.Series(values, name=trial.name)


def judged(values: pd.Series) -> pd.Series:
    """What the judges check in the second flight, from assessed variables.

    Returns the hip height (HJGD) against the required 2.35 m (horse 1.35 m + 1 m), the
    distance (DJGD) against 2 m, their margins, and whether each requirement is met (no
    deduction for height or distance when met, as the thesis applies the Code of Points).
    """
    return pd.Series(
        {
            "hip height (m)": values["HJGD"],
            "required hip height (m)": HIP_HEIGHT_REQUIRED,
            "height margin (m)": values["HJGD"] - HIP_HEIGHT_REQUIRED,
            "height met": bool(values["HJGD"] >= HIP_HEIGHT_REQUIRED),
            "distance (m)": values["DJGD"],
            "required distance (m)": DISTANCE_REQUIRED,
            "distance margin (m)": values["DJGD"] - DISTANCE_REQUIRED,
            "distance met": bool(values["DJGD"] >= DISTANCE_REQUIRED),
        },
        name=values.name,
    )


def monte_carlo(
    trial: Trial,
    perturb: Callable[[np.ndarray, np.random.Generator], np.ndarray],
    *,
    n: int = 200,
    seed: int = 0,
    cutoff: float | None = 6.0,
) -> pd.DataFrame:
    """Propagate digitizing error: assess ``n`` perturbed copies of a trial.

    Parameters
    ----------
    trial : Trial
    perturb : callable
        ``perturb(joints, rng) -> joints``: adds one realisation of digitizing error to a
        (m, 6, 2) joint array (e.g. :func:`vaultlib.synthetic.digitize`).
    n : int, keyword-only
        Number of realisations.
    seed : int, keyword-only
        Seed of the ``numpy.random.default_rng`` generator shared by the realisations.

    Returns
    -------
    pandas.DataFrame
        One row a realisation, one column a variable.
    """
    if n < 2:
        raise ValueError(f"n must be at least 2 realisations, got {n}")
    rng = np.random.default_rng(seed)
    body = body_for(trial)
    rows = []
    for _ in range(n):
        noisy = Trial(
            trial.name,
            trial.time,
            perturb(trial.joints, rng),
            trial.frames,
            trial.events,
            trial.fps,
            trial.meta,
        )
        rows.append(variables(noisy, smooth(noisy, cutoff=cutoff, body=body)))
    return pd.DataFrame(rows, columns=list(VARIABLES))


REFERENCE_KEY = "reference"  # metadata key that marks the reference trial (JSON true/false)


def judged_score(values: pd.Series) -> float:
    """The judged second flight as one number (m): height margin plus distance margin.

    ``(HJGD - 2.35) + (DJGD - 2)``: how far the hip clears the judges' required height plus how
    far the landing lies beyond their required distance, the reward of eq 34 without its
    penalties. ``values`` are assessed variables (:func:`assess`).
    """
    return float(values["HJGD"] - HIP_HEIGHT_REQUIRED + values["DJGD"] - DISTANCE_REQUIRED)


def _marked(trials: list[Trial]) -> list[Trial]:
    marked = []
    for t in trials:
        flag = t.meta.get(REFERENCE_KEY, False)
        if not isinstance(flag, bool):
            raise ValueError(
                f"trial {t.name!r}: metadata key {REFERENCE_KEY!r} must be true or false, "
                f"got {flag!r}"
            )
        if flag:
            marked.append(t)
    if len(marked) > 1:
        names = ", ".join(repr(t.name) for t in marked)
        raise ValueError(
            f"trials {names} all say {REFERENCE_KEY!r}: true; mark one reference trial only"
        )
    return marked


def reference_trial(trials) -> Trial:
    """The trial that plays the part of the thesis's trial 2, by a stated rule.

    The thesis took its best-judged vault (trial 2) as the reference: the optimizer's initial
    guess and the trial its figures compare with. The rule here: the one trial whose metadata
    says ``"reference": true`` (the book's default data mark ``trial2``); if no trial is
    marked, the trial with the highest :func:`judged_score` (the first of equals in the given
    order).

    Raises
    ------
    ValueError
        For no trials, a ``"reference"`` value that is not a JSON boolean, or more than one
        trial marked.
    """
    trials = list(trials)
    if not trials:
        raise ValueError("trials: need at least one trial")
    marked = _marked(trials)
    if marked:
        return marked[0]
    scores = [judged_score(assess(t)) for t in trials]
    return trials[int(np.argmax(scores))]


def reference_reason(trials) -> str:
    """Why :func:`reference_trial` chose its trial, as a phrase for the chapters.

    For example ``'marked "reference": true in its metadata'`` or ``'the highest judged score
    of the 2 trials (height and distance margins, 1.52 m)'``.
    """
    trials = list(trials)
    ref = reference_trial(trials)
    if _marked(trials):
        return f'marked "{REFERENCE_KEY}": true in its metadata'
    score = judged_score(assess(ref))
    if len(trials) == 1:
        return f"the only trial (height and distance margins {score:.2f} m)"
    return (
        f"the highest judged score of the {len(trials)} trials (height and distance margins, "
        f"{score:.2f} m)"
    )


def measured_vs_truth(
    trials,
    truths: dict | None = None,
    perturb: Callable | None = None,
    *,
    cutoff: float | None = 6.0,
    n: int = 200,
    seed: int = 0,
) -> pd.DataFrame:
    """Every Table III.1 variable of every trial: measured, true, and Monte-Carlo spread.

    Parameters
    ----------
    trials : sequence of Trial
        The digitized trials.
    truths : dict, optional
        Trial name -> noise-free truth Trial (synthetic data only). When a truth exists, the
        Monte-Carlo realisations perturb the truth (the spread of the estimator); otherwise
        they perturb the digitized data (a parametric bootstrap).
    perturb : callable, optional
        ``perturb(joints, rng)`` digitizing-error model; without it no spread is computed.
    cutoff : float or None, keyword-only
        Butterworth cut-off (Hz) of the assessment (the thesis: 6 Hz).
    n, seed : int, keyword-only
        Realisations and seed of the Monte Carlo; trial k uses seed + k.

    Returns
    -------
    pandas.DataFrame
        Index (trial, variable); columns ``measured``, ``truth`` (NaN without truth),
        ``mc_sd`` (NaN without ``perturb``), ``error`` (measured - truth) and ``z``
        (error / mc_sd).
    """
    truths = truths or {}
    parts = []
    for k, trial in enumerate(trials):
        part = pd.DataFrame({"measured": assess(trial, cutoff=cutoff)})
        truth = truths.get(trial.name)
        part["truth"] = assess(truth, cutoff=None) if truth is not None else np.nan
        if perturb is not None:
            base = truth if truth is not None else trial
            part["mc_sd"] = monte_carlo(base, perturb, n=n, seed=seed + k, cutoff=cutoff).std()
        else:
            part["mc_sd"] = np.nan
        parts.append(part)
    out = pd.concat(parts, keys=[t.name for t in trials], names=["trial", "variable"])
    out["error"] = out["measured"] - out["truth"]
    out["z"] = out["error"] / out["mc_sd"]
    return out
