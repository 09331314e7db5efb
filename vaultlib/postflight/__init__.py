"""The postflight: exact free flight, the thesis's sequential method, the simulated vault (ch. 5).

:mod:`~vaultlib.postflight.exact` integrates the free flight exactly (angular momentum
conserved, CM on its parabola) for prescribed joint angles; :mod:`~vaultlib.postflight.sequential`
is the thesis's nine sequential Complex optimizations and :mod:`~vaultlib.postflight.report`
checks them against the exact flight; :mod:`~vaultlib.postflight.simulation` builds chapter 5's
simulated vault (tuck from a trial, tuck depth for the somersaults, push-off observations,
animation frames).
"""

from vaultlib.postflight.exact import (
    FlightResult,
    exact_flight,
    landing_time,
    rotation_needed,
    smoothstep,
    takeoff_state,
    tuck_profile,
)
from vaultlib.postflight.report import derived_bounds, flight_report, replay_exact

__all__ = [
    "FlightResult", "exact_flight", "tuck_profile", "takeoff_state", "landing_time",
    "rotation_needed", "smoothstep", "replay_exact", "flight_report", "derived_bounds",
]  # fmt: skip
