"""The postflight: exact free flight, the thesis's sequential method, the simulated vault (ch. 5).

:mod:`~vaultlib.postflight.exact` integrates the free flight exactly (angular momentum
conserved, CM on its parabola) for prescribed joint angles;
:mod:`~vaultlib.postflight.somersault` counts somersaults on the body (the trunk, cross-checked
by the whole-body rotation), never on the forearm angle x3;
:mod:`~vaultlib.postflight.sequential` is the thesis's nine sequential Complex optimizations and
:mod:`~vaultlib.postflight.report` checks them against the exact flight and prints Table IV.8
beside other postflights' extrema; :mod:`~vaultlib.postflight.tuck` scales a trial's tuck until
the trunk turns the vault's somersaults; :mod:`~vaultlib.postflight.landing` opens it to the
stretched landing the thesis asked for and reads how it lands;
:mod:`~vaultlib.postflight.simulation` builds chapter 5's simulated vault (push-off
observations, animation frames).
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
from vaultlib.postflight.landing import (
    FINAL_INTERVAL,
    MAT_TOL_M,
    STRETCHED_TOL_DEG,
)
from vaultlib.postflight.report import (
    derived_bounds,
    flight_report,
    replay_exact,
    table_iv8_comparison,
)
from vaultlib.postflight.somersault import (
    UPRIGHT_TOL_DEG,
    forearm_turns,
    somersault_counts,
    trunk_angle,
    trunk_from_upright_deg,
    trunk_turns,
    turns_to_upright,
    whole_body_turns,
)

__all__ = [
    "FlightResult", "exact_flight", "tuck_profile", "takeoff_state", "landing_time",
    "rotation_needed", "smoothstep", "replay_exact", "flight_report", "derived_bounds",
    "table_iv8_comparison", "trunk_angle", "trunk_turns", "forearm_turns", "whole_body_turns",
    "trunk_from_upright_deg", "turns_to_upright", "UPRIGHT_TOL_DEG", "somersault_counts",
    "FINAL_INTERVAL", "MAT_TOL_M", "STRETCHED_TOL_DEG",
]  # fmt: skip
