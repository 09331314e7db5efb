"""The push-off objective of the thesis (Gervais 1986, eqs 18-34) and its implicit constraints.

The 43 variables x = (42 quintic coefficients, t_c) of :mod:`vaultlib.optimize.ritz` describe the
horse contact. From them this module computes the take-off state (the polynomials at t = t_c), the
impulses of the generalized forces (4-point Gauss-Legendre quadrature of
:func:`vaultlib.mechanics.inverse_dynamics`), the take-off velocities, the postflight height and
distance of the CM, the angular momentum, the four penalties and eq 34. Every function takes one
point (43,) or a population (m, 43) and returns scalars or arrays (m,) accordingly.

Two readings of the impulse equations (REPRODUCTION-NOTES §5, §9), ``formulation=``:

``"as_printed"``
    eqs 18, 22 and 33 literally: V_v = V_v0 + (1/M) int F_x2 dt, where F_x2 = M (yddot_cm + g)
    contains the weight, so V_v exceeds the physical value by g t_c; V_h = V_h0 + (1/M) int
    F_x1 dt; AM = AM_pt + int F_x3 dt. F_x3 is conjugate to the *clockwise* angle x3 while the
    angular momenta are counter-clockwise positive (negative for a forward salto), so eq 33
    taken literally moves AM the wrong way; it is kept as printed.
``"physical"``
    V = V0 + (1/M) int (F - M g) dt (the impulse-momentum theorem for the CM) and AM = the
    angular momentum of the take-off state about the CM (:func:`vaultlib.kinematics.
    angular_momentum`). The CM velocity of the polynomial state itself is reported beside it
    (``state_vh``, ``state_vv``): the two agree only if the polynomials' CM velocity at t = 0
    equals the preflight (V_h0, V_v0), which the thesis never imposes.

The postflight distance needs r, the horizontal distance from the take-off CM to the end of the
horse, which the thesis never gives; ``r`` defaults to DPSF - DJGD of Table IV.7 (0.207 m),
the value that makes the published table consistent (REPRODUCTION-NOTES §4).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from vaultlib import thesis
from vaultlib.constants import G
from vaultlib.optimize import chain, ritz
from vaultlib.optimize import penalties as pen
from vaultlib.segments import BodyModel, thesis_body

FORMULATIONS = ("as_printed", "physical")
N_GAUSS = 4  # quadrature nodes (thesis, "four-point Gaussian Quadrature")


@dataclass(frozen=True)
class PushoffInputs:
    """Inputs of the objective (Table IV.6 plus the horse offset r).

    Attributes
    ----------
    am_pt : float
        Preflight angular momentum (kg m^2/s), eq 33.
    am_l, am_u : float
        Band of the AM penalty (kg m^2/s), eq 32.
    v_h0, v_v0 : float
        Preflight CM velocities (m/s), eqs 18 and 22.
    b : float
        CM height minus hip height at the top of the postflight (m), eq 21.
    landing_cm_height : float
        CM height at landing (m), h of eq 23.
    r : float
        Horizontal distance from the take-off CM to the end of the horse (m), eq 24.
    weights : tuple of 4 floats
        Multipliers of the four penalties of eqs 28-32, in the order of :data:`BANDS` (V_v,
        V_h, distance, AM); 1 each in the thesis, whose eq 34 adds them unweighted, each in
        its own unit squared ((m/s)^2, (m/s)^2, m^2, (kg m^2/s)^2). Other weights test how
        much the optimum rests on that choice.
    """

    am_pt: float
    am_l: float
    am_u: float
    v_h0: float
    v_v0: float
    b: float
    landing_cm_height: float
    r: float
    weights: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)

    def __post_init__(self):
        w = tuple(float(v) for v in self.weights)
        if len(w) != 4 or not all(np.isfinite(v) and v > 0 for v in w):
            raise ValueError(f"weights: need 4 positive finite penalty weights, got {w!r}")
        object.__setattr__(self, "weights", w)

    @classmethod
    def thesis(cls, *, r: float | None = None) -> PushoffInputs:
        """Table IV.6's inputs; r defaults to Table IV.7's DPSF - DJGD (0.207 m)."""
        t6 = thesis.table("IV.6")["value"]
        if r is None:
            t7 = thesis.table("IV.7")["value"]
            r = float(t7["DPSF"] - t7["DJGD"])
        return cls(
            am_pt=float(t6["AM_pt"]), am_l=float(t6["AM_l"]), am_u=float(t6["AM_u"]),
            v_h0=float(t6["V_h0"]), v_v0=float(t6["V_v0"]), b=float(t6["b"]),
            landing_cm_height=float(t6["landing_cm_height"]), r=float(r),
        )  # fmt: skip


@lru_cache(maxsize=1)
def _default_inputs() -> PushoffInputs:
    return PushoffInputs.thesis()


@lru_cache(maxsize=1)
def _default_body() -> BodyModel:
    return thesis_body()


def _check_formulation(formulation: str) -> str:
    if formulation not in FORMULATIONS:
        raise ValueError(f"formulation must be one of {FORMULATIONS}, got {formulation!r}")
    return formulation


def _population(x) -> tuple[np.ndarray, np.ndarray, bool]:
    """(coefs (m, 7, 6), t_c (m,), single) from x of shape (43,) or (m, 43)."""
    x = np.asarray(x, dtype=float)
    single = x.ndim == 1
    coefs, t_c = ritz.unpack(np.atleast_2d(x))
    if not (t_c > 0).all():
        raise ValueError(f"x: t_c (last variable) must be > 0, got {t_c[~(t_c > 0)].tolist()}")
    return coefs, t_c, single


def impulses(coefs, t_c, body: BodyModel, *, n: int = N_GAUSS) -> np.ndarray:
    """Integrals over [0, t_c] of F_x1, F_x2, F_x3 (N s, N s, N m s), shape (m, 3).

    n-point Gauss-Legendre quadrature (4 in the thesis; the nodes and weights of
    :func:`vaultlib.optimize.ritz.gauss_legendre`) of the root forces
    (:func:`vaultlib.optimize.chain.root_forces`) on the polynomial trajectories; coefs
    (m, 7, 6), t_c (m,). The forces are not polynomials of t (they contain sines and cosines
    of the angles), so four points are not exact: the error grows with the coefficients'
    high-order terms.
    """
    return _pushoff_kinetics(coefs, np.asarray(t_c, dtype=float), body, n=n)[0]


def _pushoff_kinetics(coefs, t_c, body: BodyModel, *, n: int = N_GAUSS):
    """Impulses (m, 3) and the take-off state (ycm, vx, vy, H, AHD, each (m,)).

    The polynomials are evaluated once at the n quadrature nodes and at t_c
    (:func:`vaultlib.optimize.ritz.population_states`), the forces and the take-off state by
    the closed forms of :mod:`vaultlib.optimize.chain`.
    """
    nodes, weights = ritz.gauss_legendre(t_c, n=n)  # (m, n)
    st = ritz.population_states(coefs, np.concatenate([nodes, t_c[:, None]], axis=1))
    return chain.pushoff(st, weights, body)


@dataclass(frozen=True)
class Terms:
    """Every quantity of eqs 18-34 at one point (floats) or a population (arrays (m,)).

    t_c (s); ycm, h, height, distance, j1, j2 (m); vh, vv, state_vh, state_vv, vylb, vyub
    (m/s); tpsf (s); am (kg m^2/s); ahd (rad); p_vv, p_vh, p_dst, p_am, penalties (penalty
    units); j (eq 34, reward + penalties). ``impulse`` is (.., 3): int F_x1, F_x2, F_x3 dt.
    """

    t_c: np.ndarray
    ycm: np.ndarray
    vh: np.ndarray
    vv: np.ndarray
    state_vh: np.ndarray
    state_vv: np.ndarray
    am: np.ndarray
    ahd: np.ndarray
    h: np.ndarray
    height: np.ndarray
    tpsf: np.ndarray
    distance: np.ndarray
    j1: np.ndarray
    j2: np.ndarray
    vylb: np.ndarray
    vyub: np.ndarray
    p_vv: np.ndarray
    p_vh: np.ndarray
    p_dst: np.ndarray
    p_am: np.ndarray
    penalties: np.ndarray
    j: np.ndarray
    impulse: np.ndarray


def evaluate(
    x,
    inputs: PushoffInputs | None = None,
    body: BodyModel | None = None,
    *,
    formulation: str = "as_printed",
) -> Terms:
    """All terms of the objective at x (43,) or a population (m, 43).

    Parameters
    ----------
    x : array_like, shape (43,) or (m, 43)
        Coefficients (coordinate-major, see :func:`vaultlib.optimize.ritz.pack`) and t_c (s).
    inputs : PushoffInputs, optional
        Default :meth:`PushoffInputs.thesis`.
    body : BodyModel, optional
        Default :func:`vaultlib.segments.thesis_body`.
    formulation : {"as_printed", "physical"}, keyword-only
        Reading of the impulse equations (module docstring).

    Returns
    -------
    Terms
        Floats for one point, arrays (m,) for a population.

    Notes
    -----
    .. math:: J = -\\{(Y + V_v^2/2g - (2.35 + b)) + (V_h (V_v + \\sqrt{V_v^2 + 2gh})/g
              - (2 + r))\\} + P(V_v) + P(V_h) + P(D) + P(AM)

    with h = Y - landing CM height (eq 34).
    """
    _check_formulation(formulation)
    inputs = _default_inputs() if inputs is None else inputs
    body = _default_body() if body is None else body
    coefs, t_c, single = _population(x)
    mass = body.total_mass
    imp, state = _pushoff_kinetics(coefs, t_c, body)
    if single:  # plain floats from here on: see vaultlib.optimize.penalties.point_terms
        t_c, state, impulse = float(t_c[0]), [float(v[0]) for v in state], imp[0]
        i0, i1, i2 = (float(v) for v in impulse)
    else:
        i0, i1, i2 = imp.T
    ycm, state_vh, state_vv, state_am, ahd = state
    vh = inputs.v_h0 + i0 / mass
    if formulation == "as_printed":
        vv = inputs.v_v0 + i1 / mass
        am = inputs.am_pt + i2
    else:
        vv = inputs.v_v0 + i1 / mass - G * t_c
        am = state_am
    h = ycm - inputs.landing_cm_height
    if single:
        values = dict(
            t_c=t_c, ycm=ycm, vh=vh, vv=vv, state_vh=state_vh, state_vv=state_vv, am=am,
            ahd=ahd, h=h,
        )  # fmt: skip
        return Terms(**values, **pen.point_terms(ycm, vh, vv, am, h, inputs), impulse=impulse)
    height = pen.postflight_height(ycm, vv)
    distance = pen.postflight_distance(vh, vv, h)
    vylb, vyub = pen.vertical_velocity_bounds(ycm)
    w_vv, w_vh, w_dst, w_am = inputs.weights
    p = {
        "p_vv": w_vv * pen.band_penalty(vv, vylb, vyub),
        "p_vh": w_vh * pen.band_penalty(vh, *pen.VH_RANGE),
        "p_dst": w_dst * pen.band_penalty(distance, *pen.DST_RANGE),
        "p_am": w_am * pen.band_penalty(am, inputs.am_l, inputs.am_u),
    }
    penalties = sum(p.values())
    j1, j2 = pen.height_term(height, inputs.b), pen.distance_term(distance, inputs.r)
    values = dict(
        t_c=t_c, ycm=ycm, vh=vh, vv=vv, state_vh=state_vh, state_vv=state_vv, am=am, ahd=ahd,
        h=h, height=height, tpsf=pen.flight_time(vv, h), distance=distance, j1=j1, j2=j2,
        vylb=vylb, vyub=vyub, **p, penalties=penalties,
        j=-(j1 + j2) + penalties, impulse=imp,
    )  # fmt: skip
    return Terms(**values)


def objective(x, inputs=None, body=None, *, formulation="as_printed", which="full"):
    """Eq 34 (``which="full"``) or its penalties only (``"penalties"``, the thesis's 0.0999).

    x (43,) -> float; (m, 43) -> (m,). Other arguments as in :func:`evaluate`.
    """
    if which not in ("full", "penalties"):
        raise ValueError(f"which must be 'full' or 'penalties', got {which!r}")
    terms = evaluate(x, inputs, body, formulation=formulation)
    return terms.j if which == "full" else terms.penalties


BANDS = ("vv", "vh", "distance", "am")  # the four penalized quantities of eqs 28-32


def band_excess(terms: Terms, inputs: PushoffInputs | None = None) -> np.ndarray:
    """How far each penalized quantity lies outside its band, (m, 8) or (8,) (its units).

    Columns: for each of :data:`BANDS` (V_v, V_h in m/s; D in m; AM in kg m^2/s), first
    ``low - value``, then ``value - high``: positive outside the band on that side, times the
    square root of the band's weight (``inputs.weights``, 1 in the thesis). Wherever
    ``low <= high`` (for V_v: VYLB <= VYUB, a take-off CM between 2.157 and 2.754 m) each
    penalty of eqs 28-32 is the sum of the squares of its two columns' positive parts, so
    eq 34 = -(J1 + J2) + sum(max(0, excess)^2) (the smooth reformulation of
    :mod:`vaultlib.optimize.local` rests on this; a test checks it).
    """
    inputs = _default_inputs() if inputs is None else inputs
    lows = (terms.vylb, pen.VH_RANGE[0], pen.DST_RANGE[0], inputs.am_l)
    highs = (terms.vyub, pen.VH_RANGE[1], pen.DST_RANGE[1], inputs.am_u)
    values = (terms.vv, terms.vh, terms.distance, terms.am)
    cols = []
    for v, lo, hi, w in zip(values, lows, highs, inputs.weights, strict=True):
        root = np.sqrt(w)  # weight w on the square: the excess scaled by sqrt(w)
        cols += [root * (lo - v), root * (v - hi)]
    return np.stack(np.broadcast_arrays(*cols), axis=-1)
