"""Table IV.7's performance variables from a push-off solution, and the published point.

:func:`from_takeoff` turns a take-off state (CM height and velocities, angular momentum, AHD,
t_c) into the variables of Table IV.7 with the thesis's projectile relations; :func:`table_iv7`
does it for a 43-vector through :func:`vaultlib.optimize.objective.evaluate`. The published
optimum is evaluated in the model by :mod:`vaultlib.optimize.published`.

AHTO is computed as atan2(VVTO, HVTO), the angle of the take-off velocity above the
horizontal. For Table IV.7's velocities that is 0.634 rad, not the printed 0.715: the thesis
must have used another velocity (REPRODUCTION-NOTES §9).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from vaultlib.optimize import objective as obj
from vaultlib.optimize import penalties as pen

TABLE_IV7_INDEX = (
    "THC", "TPSF", "HCMTO", "HJGD", "HCM", "DJGD", "DPSF", "HVTO", "VVTO", "DELTA_HVH",
    "DELTA_VVH", "AHD", "AHTO", "AMPSF",
)  # fmt: skip


def from_takeoff(t_c, hcmto, hvto, vvto, am, ahd, inputs: obj.PushoffInputs | None = None):
    """Table IV.7's variables from a take-off state (pandas Series, SI units).

    HCM by eq 19, TPSF by eq 47 (fall to the landing CM height), DPSF = HVTO TPSF (eq 23),
    HJGD = HCM - b, DJGD = DPSF - r, DELTA_HVH = HVTO - V_h0, DELTA_VVH = VVTO - V_v0,
    AHTO = atan2(VVTO, HVTO).
    """
    inp = obj.PushoffInputs.thesis() if inputs is None else inputs
    h = hcmto - inp.landing_cm_height
    hcm = float(pen.postflight_height(hcmto, vvto))
    tpsf = float(pen.flight_time(vvto, h))
    dpsf = float(pen.postflight_distance(hvto, vvto, h))
    values = [
        t_c, tpsf, hcmto, hcm - inp.b, hcm, dpsf - inp.r, dpsf, hvto, vvto, hvto - inp.v_h0,
        vvto - inp.v_v0, ahd, float(np.arctan2(vvto, hvto)), am,
    ]  # fmt: skip
    return pd.Series(np.array(values, dtype=float), index=list(TABLE_IV7_INDEX), name="value")


def table_iv7(x, inputs=None, body=None, *, formulation: str = "as_printed") -> pd.Series:
    """Table IV.7's variables at the 43-vector x (pandas Series indexed like Table IV.7)."""
    t = obj.evaluate(x, inputs, body, formulation=formulation)
    return from_takeoff(t.t_c, t.ycm, t.vh, t.vv, t.am, t.ahd, inputs)


__all__ = ["TABLE_IV7_INDEX", "from_takeoff", "table_iv7"]
