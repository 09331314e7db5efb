"""Projectile terms and penalties of the push-off objective (Gervais 1986, eqs 19-32, 47).

Plain formulas of the take-off state, independent of the polynomials: each takes floats or
arrays (broadcast) and returns the same shape. Used by :mod:`vaultlib.optimize.objective`.
The ranges are those of Dillman et al. (1985) as the thesis quotes them.
"""

from __future__ import annotations

import math

import numpy as np

from vaultlib.constants import DISTANCE_REQUIRED, HIP_HEIGHT_REQUIRED, G
from vaultlib.deterministic import peak_height

# Dillman et al. (1985) ranges used by the thesis's penalties (eqs 26-31)
CM_PEAK_RANGE = (2.74, 3.01)  # postflight CM peak height (m), eq 26
VV_RANGE = (2.24, 3.38)  # take-off vertical CM velocity (m/s), VYLB/VYUB
VH_RANGE = (3.01, 3.97)  # take-off horizontal CM velocity (m/s), eq 30
DST_RANGE = (2.619, 3.851)  # postflight CM distance (m), eq 31


def band_penalty(value, low, high):
    """Parabolic penalty of eqs 28-32: (v - low)^2 below, (v - high)^2 above, 0 inside."""
    v = np.asarray(value, dtype=float)
    return np.where(v < low, (v - low) ** 2, np.where(v > high, (v - high) ** 2, 0.0))


def vertical_velocity_bounds(ycm):
    """VYLB and VYUB (m/s) of eq 27 and the text after it, from the take-off CM height (m).

    The square roots are guarded with max(0, .) (a CM above 2.74 m needs no velocity).
    """
    y = np.asarray(ycm, dtype=float)
    lo = np.maximum(VV_RANGE[0], np.sqrt(2 * G * np.maximum(0.0, CM_PEAK_RANGE[0] - y)))
    hi = np.minimum(VV_RANGE[1], np.sqrt(2 * G * np.maximum(0.0, CM_PEAK_RANGE[1] - y)))
    return lo, hi


def postflight_height(ycm, vv):
    """Peak CM height of the postflight (m), eq 19: Y_cm + V_v^2 / 2g (V_v < 0 peaks at Y_cm).

    :func:`vaultlib.deterministic.peak_height` with a downward take-off velocity counted as 0.
    """
    return peak_height(np.asarray(ycm, dtype=float), np.maximum(np.asarray(vv, dtype=float), 0.0))


def flight_time(vv, h):
    """Time (s) to fall to h below the take-off CM height, eq 47 (root guarded by max(0, .))."""
    vv = np.asarray(vv, dtype=float)
    return (vv + np.sqrt(np.maximum(0.0, vv**2 + 2 * G * np.asarray(h, dtype=float)))) / G


def postflight_distance(vh, vv, h):
    """Horizontal CM travel in the postflight (m), eq 23: V_h T_psf."""
    return np.asarray(vh, dtype=float) * flight_time(vv, h)


def height_term(height, b):
    """J_1 of eq 21 (m): peak CM height minus (horse + 1 m + b)."""
    return np.asarray(height, dtype=float) - (HIP_HEIGHT_REQUIRED + b)


def distance_term(distance, r):
    """J_2 of eq 24 (m): postflight distance minus (2 m + r)."""
    return np.asarray(distance, dtype=float) - (DISTANCE_REQUIRED + r)


def _band(v: float, low: float, high: float) -> float:
    # d * d, as NumPy squares (x ** 2 on floats calls libm's pow, at times 1 ulp away)
    d = v - low if v < low else v - high if v > high else 0.0
    return d * d


def point_terms(ycm: float, vh: float, vv: float, am: float, h: float, inputs) -> dict:
    """The terms above for one take-off state, in plain floats (the same formulas).

    A single point through NumPy pays ~1 us a ufunc call on arrays of one element, more
    than the arithmetic: the local searches and the Complex evaluate points one at a time,
    so :func:`vaultlib.optimize.objective.evaluate` takes this path for a single x (a test
    checks that both paths agree to the last bits of round-off).

    Parameters
    ----------
    ycm, vh, vv, am, h : float
        Take-off CM height (m), velocities (m/s), angular momentum (kg m^2/s) and the fall
        to the landing CM height (m).
    inputs : PushoffInputs
        b, r (m), the angular momentum band (kg m^2/s) and the penalties' weights.

    Returns
    -------
    dict
        height, tpsf, distance, vylb, vyub, p_vv, p_vh, p_dst, p_am, penalties, j1, j2, j.
    """
    up = max(vv, 0.0)
    height = ycm + up * up / (2 * G)
    tpsf = (vv + math.sqrt(max(0.0, vv * vv + 2 * G * h))) / G
    distance = vh * tpsf
    vylb = max(VV_RANGE[0], math.sqrt(2 * G * max(0.0, CM_PEAK_RANGE[0] - ycm)))
    vyub = min(VV_RANGE[1], math.sqrt(2 * G * max(0.0, CM_PEAK_RANGE[1] - ycm)))
    w_vv, w_vh, w_dst, w_am = inputs.weights  # 1 each in the thesis
    p = {
        "p_vv": w_vv * _band(vv, vylb, vyub),
        "p_vh": w_vh * _band(vh, *VH_RANGE),
        "p_dst": w_dst * _band(distance, *DST_RANGE),
        "p_am": w_am * _band(am, inputs.am_l, inputs.am_u),
    }
    penalties = p["p_vv"] + p["p_vh"] + p["p_dst"] + p["p_am"]
    j1 = height - (HIP_HEIGHT_REQUIRED + inputs.b)
    j2 = distance - (DISTANCE_REQUIRED + inputs.r)
    return dict(
        height=height, tpsf=tpsf, distance=distance, vylb=vylb, vyub=vyub, **p,
        penalties=penalties, j1=j1, j2=j2, j=-(j1 + j2) + penalties,
    )  # fmt: skip
