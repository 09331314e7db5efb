"""The smoothing of a trial: its generalized coordinates, unwrapped, filtered and differentiated.

Every chapter that needs a trial's q, qdot or qddot gets them from :func:`smooth_trial`: the
assessment (Table III.1), the cut-off explorer, the selector study, the individual bounds and
the fitted start of the optimization. What comes after (CM, angular momentum, a phase's
extrema) is the caller's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vaultlib.film import Trial
from vaultlib.kinematics import joints_to_q
from vaultlib.smoothing.filters import butterworth, central_difference


@dataclass(frozen=True)
class SmoothedTrial:
    """A trial's generalized coordinates after :func:`smooth_trial`, time along axis 0.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Frame times (s).
    q : ndarray, shape (n, 7)
        x1, x2 (m), the wrist; x3..x7 (rad), the forearm angle and the elbow, shoulder, hip and
        knee angles, each unwrapped along time (continuous, not confined to (-pi, pi]).
    qdot, qddot : ndarray, shape (n, 7)
        First and second time derivatives of ``q`` (m/s, rad/s; m/s^2, rad/s^2).
    """

    time: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    qddot: np.ndarray


def smooth_trial(
    trial: Trial,
    /,
    *,
    cutoff=6.0,
    order: int = 2,
    correct: bool = False,
    padtype: str | None = "odd",
    padlen: int | None = None,
) -> SmoothedTrial:
    """Unwrapped, low-passed generalized coordinates of a trial and their derivatives.

    Parameters
    ----------
    trial : vaultlib.film.Trial
        Joint positions (n, 6, 2) in m at ``trial.fps`` frames/s.
    cutoff : float, array_like of shape (7,), or None, keyword-only
        Cut-off (Hz) of the dual-pass Butterworth filter, each in (0, fps/2): one for every
        coordinate (the thesis: 6 Hz), or one per coordinate x1..x7. ``None`` keeps the raw
        coordinates (noise-free truth, or the raw record of a cut-off selector).
    order, correct, padtype, padlen : keyword-only
        Passed to :func:`vaultlib.smoothing.butterworth` (defaults: the thesis's filter,
        second order a pass, no Winter correction, odd extension of scipy's length).

    Returns
    -------
    SmoothedTrial
        ``q`` (n, 7) in m and rad, ``qdot`` and ``qddot`` (n, 7) in m/s, rad/s and m/s^2,
        rad/s^2, and the frame times (n,) s. The trial is not modified.

    Notes
    -----
    Three steps over the **whole film**, as the thesis did:

    1. q from the joints (:func:`vaultlib.kinematics.joints_to_q`) with every angle x3..x7
       unwrapped along time (``numpy.unwrap`` along axis 0): a somersault accumulates in x3,
       and a relative angle that passes +-pi (a tucked hip, a shoulder far behind the trunk)
       goes on instead of jumping by 2 pi, which would ring through the filter. The first
       frame's angles stay in (-pi, pi].
    2. Each column filtered forward and backward (zero phase) at its cut-off.
    3. Derivatives by central differences with one-sided second-order ends
       (:func:`vaultlib.smoothing.central_difference`, :math:`\\Delta t = 1/f_s`).

    A caller that needs derivatives within one phase only differentiates ``q[rows]`` itself.

    Examples
    --------
    >>> from vaultlib import film
    >>> s = smooth_trial(film.load_trials()[0])
    >>> s.q.shape == s.qdot.shape == s.qddot.shape == (len(s.time), 7)
    True
    """
    q = joints_to_q(trial.joints)
    q[:, 2:] = np.unwrap(q[:, 2:], axis=0)
    options = dict(order=order, correct=correct, padtype=padtype, padlen=padlen)
    if cutoff is not None and np.ndim(cutoff) == 0:
        q = butterworth(q, trial.fps, cutoff, **options)
    elif cutoff is not None:
        fc = np.asarray(cutoff, dtype=float)
        if fc.shape != (q.shape[1],):
            raise ValueError(f"cutoff must be a float or of shape ({q.shape[1]},), got {fc.shape}")
        out = np.empty_like(q)
        for f in dict.fromkeys(fc.tolist()):  # the columns of one cut-off filtered together
            cols = fc == f
            out[:, cols] = butterworth(q[:, cols], trial.fps, f, **options)
        q = out
    dt = 1.0 / trial.fps
    qdot = central_difference(q, dt)
    qddot = central_difference(q, dt, order=2)
    return SmoothedTrial(np.array(trial.time, dtype=float), q, qdot, qddot)
