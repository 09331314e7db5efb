"""Tests of vaultlib.lagrangian: the symbolic derivation checked against kinematics and eq 13.

The derived positions and Lagrangian are compared with vaultlib.kinematics (independent of the
derivation) and with eq 13's grouped form; the symbolic equations of motion with the lambdified
inverse dynamics of vaultlib.mechanics along random smooth motions with analytic derivatives.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from signals import random_motion

from vaultlib import kinematics as kin
from vaultlib import lagrangian
from vaultlib import mechanics as mech
from vaultlib.constants import G
from vaultlib.segments import body_model, thesis_body

BODY = thesis_body()
T = np.linspace(0.0, 0.3, 31)


_motion = random_motion


def test_positions_match_kinematics():
    der = lagrangian.derivation()
    s = der.symbols
    f = sp.lambdify((*s.q, *s.params), [list(c) for c in der.com], modules="numpy")
    q, _, _ = _motion(0)(T)
    com = np.array(f(*q.T, *mech.parameter_values(BODY, G)))  # (5, 2, n)
    np.testing.assert_allclose(np.moveaxis(com, -1, 0), kin.segment_com(q, BODY), atol=1e-12)


def _coefficients(lag, s):
    """Coefficients of L on every velocity product, and its velocity-free part (sympy)."""
    zero = {v: 0 for v in s.qdot}
    out = {"potential": lag.subs(zero)}
    for i in range(7):
        for j in range(i, 7):
            c = lag.diff(s.qdot[i], s.qdot[j]).subs(zero)
            out[(i, j)] = c if i != j else c / 2
    return out


@pytest.mark.parametrize("which", ["random body", "thesis body"])
def test_lagrangian_coefficients_are_eq13_grouping_constants(which):
    """Each coefficient of the derived L equals eq 13's, built from grouping_constants()."""
    rng = np.random.default_rng(7)
    if which == "thesis body":
        body = BODY
    else:
        body = body_model(rng.uniform(50, 90), rng.uniform(0.2, 0.6, 5))
    raw, s = lagrangian.lagrangian_symbolic()
    grouped, _ = lagrangian.lagrangian_symbolic(grouped=True)
    params = dict(zip(s.params, mech.parameter_values(body, G), strict=True))
    consts = {sp.Symbol(k): v for k, v in mech.grouping_constants(body).items()}
    c_raw = _coefficients(raw.subs(params), s)
    c_grouped = _coefficients(grouped.subs(consts).subs(s.g, G), s)
    assert c_raw.keys() == c_grouped.keys()
    angles = rng.uniform(-np.pi, np.pi, (5, 7))
    # every coefficient in one lambdify each (the same printed expression per entry, so the
    # same values as one function per coefficient, for 2 compilations instead of 2 per key)
    keys = list(c_raw)
    diff = sp.lambdify(s.q, [c_raw[key] - c_grouped[key] for key in keys], modules="numpy")
    scales = sp.lambdify(s.q, [c_raw[key] for key in keys])(*angles[0])
    values = [diff(*point) for point in angles]
    for i, key in enumerate(keys):
        scale = 1.0 + abs(float(scales[i]))
        for value in values:
            assert abs(value[i]) < 1e-10 * scale, key


@pytest.mark.parametrize("form", ["segment angles", "coordinates"])
def test_eqs_15_to_17_corrected(form):
    """The grouped equations of motion equal inverse_dynamics; eqs 15-16 with dots restored."""
    eom, (coords, rates, accels) = lagrangian.equations_of_motion_symbolic(form=form)
    consts = {sp.Symbol(k): v for k, v in mech.grouping_constants(BODY).items()}
    expr = list(eom.subs(consts).subs(lagrangian.chain_symbols().g, G))
    f = sp.lambdify((*coords, *rates, *accels), expr, "numpy")
    q, qd, qdd = _motion(4)(T)
    if form == "segment angles":
        args = [np.column_stack([x[:, :2], kin.segment_angles(x)]) for x in (q, qd, qdd)]
    else:
        args = [q, qd, qdd]
    grouped = np.column_stack(
        [np.broadcast_to(v, T.shape) for v in f(*args[0].T, *args[1].T, *args[2].T)]
    )
    forces = mech.inverse_dynamics(q, qd, qdd, BODY)
    np.testing.assert_allclose(grouped, forces, atol=1e-9 * np.abs(forces).max())
    # eq 15: F_x1 = M xddot1 + sum_j A_j (thetaddot_j S_j + thetadot_j^2 C_j), and eq 16 + Mg
    th, thd, thdd = (kin.segment_angles(x) for x in (q, qd, qdd))
    a = np.array([consts[sp.Symbol(f"A{j}")] for j in range(1, 6)])
    m = BODY.total_mass
    eq15 = m * qdd[:, 0] + (thdd * np.sin(th) + thd**2 * np.cos(th)) @ a
    eq16 = m * qdd[:, 1] + (thdd * np.cos(th) - thd**2 * np.sin(th)) @ a + m * G
    np.testing.assert_allclose(forces[:, 0], eq15, rtol=1e-10)
    np.testing.assert_allclose(forces[:, 1], eq16, rtol=1e-10)


def test_symbolic_outputs_are_compact():
    lag, s = lagrangian.lagrangian_symbolic(grouped=True)
    assert lag.free_symbols >= set(s.q[1:]) | set(s.qdot) | {sp.Symbol("B10")}
    assert s.q[0] not in lag.free_symbols  # horizontal position is cyclic
    latex = sp.latex(lag, symbol_names=s.latex_names)
    assert r"\dot{x}_{7}" in latex


def test_to_latex_puts_dots_on_rates():
    eqs, _ = lagrangian.equations_of_motion_symbolic()
    text = lagrangian.to_latex(eqs[0])
    assert r"\ddot{\theta}_{1}" in text and r"\dot{\theta}_{1}" in text
    assert r"\ddot{x}_{1}" in text and "thetadot" not in text and "xddot" not in text


def test_bad_form():
    with pytest.raises(ValueError, match="form must be"):
        lagrangian.equations_of_motion_symbolic(form="thesis")


def test_mechanics_re_exports_the_symbolic_names():
    """Notebooks call mechanics.lagrangian_symbolic etc.: the same objects as lagrangian's."""
    for name in ["chain_symbols", "derivation", "lagrangian_symbolic", "to_latex",
                 "equations_of_motion_symbolic", "grouping_constants_symbolic", "ChainSymbols",
                 "Derivation", "segment_angles_symbolic", "N_Q", "N_SEG"]:  # fmt: skip
        assert getattr(mech, name) is getattr(lagrangian, name), name
