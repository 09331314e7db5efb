"""Tests for the synthetic reconstruction (vaultlib.synthetic*): physics on the committed truth,
Table IV.1, the digitizing-error model, bad input, and regeneration (within the contact solve's
tolerance on any machine, bit for bit on the one that wrote data/trials)."""

import json
import os
from pathlib import Path

import numpy as np
import pytest
from numeric_files import csv_differences, json_differences
from threadpoolctl import threadpool_limits

from vaultlib import film, thesis
from vaultlib import kinematics as kin
from vaultlib.constants import G
from vaultlib.segments import thesis_body
from vaultlib.synthetic import TRIALS, build_truth, load_truth, targets, write_trial
from vaultlib.synthetic.build import HAND_LENGTH
from vaultlib.synthetic.check import achieved, reaction_force, sign_change_report, table_iv1_check
from vaultlib.synthetic.contact import FEASIBILITY, solve_contact
from vaultlib.synthetic.flight import JointPlan, flight, rate_fade, smoothstep
from vaultlib.synthetic.model import centroidal, chain_constants, complex_step_jacobian
from vaultlib.synthetic.noise import (
    SLOW_CUTOFF_HZ,
    TOTAL_M,
    WHITE_M,
    digitize,
    residual_sign_changes,
    slow_gain,
)

DATA = Path(__file__).resolve().parents[2] / "data" / "trials"
BODY = thesis_body()
DT = 0.01


@pytest.fixture(scope="module", params=TRIALS)
def truth(request):
    return load_truth(request.param, DATA)


def _random_state(n=6, seed=0):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, 7)), 3 * rng.normal(size=(n, 7)), 30 * rng.normal(size=(n, 7))


# --- the closed forms used by the solver agree with vaultlib.kinematics ---------------------
def test_closed_forms_match_kinematics():
    q, qd, qdd = _random_state()
    o = centroidal(q, qd, qdd, chain_constants(BODY))
    np.testing.assert_allclose(o["cm"], kin.center_of_mass(q, BODY), atol=1e-13)
    np.testing.assert_allclose(o["v_cm"], kin.center_of_mass_velocity(q, qd, BODY), atol=1e-12)
    np.testing.assert_allclose(o["H"], kin.angular_momentum(q, qd, BODY), atol=1e-11)
    h = 1e-6  # central differences along the motion: truncation ~h^2, rounding ~1e-16/h
    ahead, back = (q + h * qd, qd + h * qdd), (q - h * qd, qd - h * qdd)
    dh = (kin.angular_momentum(*ahead, BODY) - kin.angular_momentum(*back, BODY)) / (2 * h)
    dv = kin.center_of_mass_velocity(*ahead, BODY) - kin.center_of_mass_velocity(*back, BODY)
    np.testing.assert_allclose(o["Hdot"], dh, atol=1e-6 * np.abs(dh).max())
    np.testing.assert_allclose(o["a_cm"], dv / (2 * h), atol=1e-6 * np.abs(dv).max() / h)


def test_complex_step_matches_finite_differences():
    q, qd, qdd = _random_state(3, seed=1)
    const = chain_constants(BODY)

    def fun(a, b, c):
        o = centroidal(a, b, c, const)
        return np.column_stack([o["Hdot"], o["F"], o["cop_moment"]])

    value, dq, dqd, dqdd = complex_step_jacobian(fun, q, qd, qdd)
    for k, (d, arr) in enumerate(zip((dq, dqd, dqdd), (q, qd, qdd), strict=True)):
        for c in range(7):
            step = np.zeros_like(arr)
            step[:, c] = 1e-6
            args = [q, qd, qdd]
            plus, minus = list(args), list(args)
            plus[k], minus[k] = arr + step, arr - step
            fd = (fun(*plus) - fun(*minus)) / 2e-6
            np.testing.assert_allclose(d[:, :, c], fd, rtol=1e-5, atol=1e-4)


def test_blend_functions_are_smooth_steps():
    s = np.linspace(0, 1, 2001)
    f, df, ddf = smoothstep(s, 0.2, 0.6)
    assert f[0] == 0 and f[-1] == 1
    np.testing.assert_allclose(np.gradient(f, s), df, atol=1e-4)
    # the third derivative jumps by 60 / 0.4^3 at the ends: one-step error h * 937 / 2 ~ 0.23
    np.testing.assert_allclose(np.gradient(df, s), ddf, atol=0.3)
    p, dp, ddp = rate_fade(s, 0.3)
    assert p[0] == 0 and dp[0] == 1 and np.all(p[s >= 0.3] == 0)
    np.testing.assert_allclose(np.gradient(p, s, edge_order=2), dp, atol=1e-3)


# --- physics of the committed truth -----------------------------------------------------------
def _phases(t):
    e = t.events
    return (slice(0, e["hand_contact"]), slice(e["hand_contact"], e["takeoff"]),
            slice(e["takeoff"], e["landing"] + 1))  # fmt: skip


def test_flight_is_ballistic_with_constant_angular_momentum(truth):
    pre, _, post = _phases(truth)
    const = chain_constants(BODY)
    for rows in (pre, post):
        q, qd, qdd = truth.q[rows], truth.qd[rows], truth.qdd[rows]
        o = centroidal(q, qd, qdd, const)
        np.testing.assert_allclose(o["a_cm"], np.tile([0.0, -G], (len(q), 1)), atol=1e-8)
        h = kin.angular_momentum(q, qd, BODY)
        assert np.ptp(h) < 1e-8 * abs(h[0])
        # independent of the stored rates: CM from positions only, second differences
        # (exact for a parabola up to the integration tolerance 1e-12 and rounding ~1e-16/DT^2)
        cm = kin.center_of_mass(q, BODY)
        acc = np.diff(cm, 2, axis=0) / DT**2
        np.testing.assert_allclose(acc, np.tile([0.0, -G], (len(acc), 1)), atol=1e-6)
        # stored rates and accelerations are the derivatives of the stored positions: the
        # cubic Hermite rule q[i+1] - q[i] = DT (qd[i] + qd[i+1]) / 2 + DT^2 (qdd[i] -
        # qdd[i+1]) / 12 errs by O(DT^5) (~1e-5 for the take-off's fading joint rates)
        step = DT * (qd[1:] + qd[:-1]) / 2 + DT**2 * (qdd[:-1] - qdd[1:]) / 12
        np.testing.assert_allclose(np.diff(q, axis=0), step, atol=1e-4)


def test_contact_reaction_pushes_with_centre_of_pressure_in_the_hand(truth):
    t, force, offset = reaction_force(truth, n=401)
    weight = BODY.total_mass * G
    assert np.all(force[:, 1] >= -1e-6 * weight)
    ok = force[:, 1] > 0.05 * weight
    # imposed (wrist to 1 cm short of the fingertips) at the 80 collocation points; between
    # them it stays under the hand wherever the hands carry 5 % of the weight (below that the
    # CoP is a ratio of vanishing terms, and the book says so)
    assert np.all(offset[ok] >= -0.002) and np.all(offset[ok] <= HAND_LENGTH)
    # dH/dt (finite differences of kinematics.angular_momentum on the spline) equals the moment
    # of the reaction about the CM, with the force applied at the centre of pressure
    q, qd, _ = truth.contact.state(t)
    h = kin.angular_momentum(q, qd, BODY)
    rho = kin.center_of_mass(q, BODY) - q[:, :2]
    s = np.nan_to_num(offset)
    moment = -(rho[:, 0] * force[:, 1] - rho[:, 1] * force[:, 0]) + s * force[:, 1]
    dh = np.gradient(h, t, edge_order=2)
    np.testing.assert_allclose(dh[ok], moment[ok], atol=0.01 * np.abs(moment).max())


def test_events_are_continuous(truth):
    e = truth.events
    q0, qd0, _ = truth.contact.state(0.0)
    qc, qdc, _ = truth.contact.state(truth.contact.tc)
    np.testing.assert_allclose(truth.q[e["hand_contact"]], q0[0], atol=1e-12)
    np.testing.assert_allclose(truth.qd[e["hand_contact"]], qd0[0], atol=1e-12)
    np.testing.assert_allclose(truth.q[e["takeoff"]], qc[0], atol=1e-9)
    np.testing.assert_allclose(truth.qd[e["takeoff"]], qdc[0], atol=1e-9)
    # angular momentum and CM velocity carry over both events
    h = kin.angular_momentum(truth.q, truth.qd, BODY)
    v = kin.center_of_mass_velocity(truth.q, truth.qd, BODY)
    for before, at in ((e["hand_contact"] - 1, e["hand_contact"]), (e["landing"], e["takeoff"])):
        assert h[at] == pytest.approx(h[before], rel=1e-9)
    np.testing.assert_allclose(v[e["hand_contact"]], v[e["hand_contact"] - 1]
                               + DT * np.array([0.0, -G]), atol=1e-9)  # fmt: skip
    # the frame before hand contact follows from the contact state (trapezoid rule, O(DT^3))
    i = e["hand_contact"]
    pred = truth.q[i] - DT * (truth.qd[i] + truth.qd[i - 1]) / 2
    np.testing.assert_allclose(truth.q[i - 1], pred, atol=5e-3)


def test_joint_ranges_tables_iv4_and_iv8(truth):
    lower, upper = thesis.implicit_bounds()
    t = np.linspace(0, truth.contact.tc, 401)
    # imposed at 61 instants (bounds="grid"); between them the spline overshoots by less
    # than 0.1 % of a position or rate range's width and 2 % of an acceleration range's
    tol = np.array([[1e-3], [1e-3], [2e-2]]) * (upper - lower)
    for k, values in enumerate(truth.contact.state(t)):
        assert np.all(values >= lower[k] - tol[k]) and np.all(values <= upper[k] + tol[k]), k
    # postflight joint angles x3..x7 inside Table IV.8 (the wrist x1, x2 and the rates are
    # compared in the book: IV.8 holds means of the trials' extremes, not hard limits)
    _, _, post = _phases(truth)
    iv8 = thesis.table("IV.8").xs("position", level="kind")
    angles = truth.q[post][:, 2:]
    assert np.all(angles >= iv8["min"].to_numpy()[2:] - 1e-9)
    assert np.all(angles <= iv8["max"].to_numpy()[2:] + 1e-9)


def test_table_iv1_matched_within_one_percent():
    df = table_iv1_check(DATA)
    matched = df[df["role"] == "matched"]
    assert len(matched) == 33
    assert (matched["rel_error"].abs() < 0.01).all(), matched[matched["rel_error"].abs() >= 0.01]
    derived = df.xs("DELTA_VVH", level="variable")
    np.testing.assert_allclose(derived["reconstruction"], derived["thesis"], atol=2e-3)


def test_hcm_and_dpsf_follow_ballistics(truth):
    got = achieved(truth)
    assert got["HCM"] == pytest.approx(got["HCMTO"] + got["VVTO"] ** 2 / (2 * G))
    assert got["DPSF"] == pytest.approx(got["HVTO"] * got["TPSF"], rel=1e-9)


# --- the digitized files ----------------------------------------------------------------------
def test_digitized_error_statistics():
    errs = []
    for name in TRIALS:
        dig, tru = (
            film.load_trial(DATA / f"{name}.json"),
            film.load_trial(DATA / "truth" / f"{name}.json"),
        )
        assert dig.events == tru.events and np.array_equal(dig.time, tru.time)
        errs.append((dig.joints - tru.joints).reshape(len(dig.time), -1))
    err = np.concatenate(errs)
    assert abs(err.mean()) < 2e-3
    assert 0.85 * TOTAL_M < err.std() < 1.15 * TOTAL_M
    # second differences see the white part (variance x 6); the slow part adds almost nothing
    white = np.concatenate([np.diff(e, 2, axis=0) for e in errs]).std() / np.sqrt(6)
    assert 0.85 * WHITE_M < white < 1.2 * WHITE_M


def test_trial2_span_and_sign_changes():
    report = sign_change_report(DATA)
    assert report.loc["trial2", "n_points"] == 124
    counts = report.loc["trial2", ["4 Hz", "6 Hz", "8 Hz"]].to_numpy()
    assert np.all(np.diff(counts) > 0)  # more sign changes as less is smoothed away
    # the digitizing error adds sign changes to those the filter leaves in the true motion
    truth_x1 = film.load_trial(DATA / "truth" / "trial2.json").joints[:, 0, 0]
    assert np.all(counts > residual_sign_changes(truth_x1, 100.0))


def test_digitize_is_reproducible_and_does_not_mutate():
    x = np.zeros((50, 6, 2))
    a = digitize(x, np.random.default_rng(5))
    b = digitize(x, np.random.default_rng(5))
    assert np.array_equal(a, b) and not np.any(x)


def test_digitize_draws_what_scipys_dual_pass_butterworth_draws_bit_for_bit():
    """The committed trials were drawn with sosfiltfilt(butter(2, fc, fs)) on the (n, 6, 2)
    array; the shared vaultlib.smoothing.butterworth must give the same bits, so that
    ``python -m vaultlib.synthetic`` rewrites data/trials unchanged."""
    from scipy.signal import butter, sosfiltfilt

    n, pad, fs = 60, 200, 100.0
    x = np.random.default_rng(2).normal(size=(n, 6, 2))
    rng = np.random.default_rng(9)
    white = rng.normal(0.0, WHITE_M, size=x.shape)
    raw = rng.normal(0.0, 1.0, size=(n + 2 * pad, 6, 2))
    sos = butter(2, SLOW_CUTOFF_HZ, fs=fs, output="sos")
    impulse = np.zeros(4 * pad + 1)
    impulse[2 * pad] = 1.0
    gain = np.sqrt((sosfiltfilt(sos, impulse, axis=0) ** 2).sum())
    assert slow_gain(SLOW_CUTOFF_HZ, fs) == gain
    slow = sosfiltfilt(sos, raw, axis=0)[pad : pad + n] / gain
    expected = x + white + np.sqrt(TOTAL_M**2 - WHITE_M**2) * slow
    np.testing.assert_array_equal(digitize(x, np.random.default_rng(9), fs=fs), expected)


# --- bad input ----------------------------------------------------------------------------------
def test_bad_input_raises():
    with pytest.raises(ValueError, match="truth_joints"):
        digitize(np.zeros((5, 6)), np.random.default_rng(0))
    with pytest.raises(ValueError, match="white"):
        digitize(np.zeros((5, 6, 2)), np.random.default_rng(0), white=0.01, total=0.001)
    with pytest.raises(ValueError, match="film_error must have shape"):
        digitize(np.zeros((5, 6, 2)), np.random.default_rng(0), film_error=np.zeros((4, 6, 2)))
    with pytest.raises(ValueError, match="slow_cutoff"):
        digitize(np.zeros((5, 6, 2)), np.random.default_rng(0), slow_cutoff=60.0)
    with pytest.raises(ValueError, match="trial name"):
        targets("trial4")
    with pytest.raises(ValueError, match="lacks"):
        solve_contact({"THC": 0.2}, BODY)
    with pytest.raises(ValueError, match="THC"):
        solve_contact({**targets("trial2"), "THC": 0.3}, BODY)
    with pytest.raises(ValueError, match="truth state file"):
        load_truth("trial1", DATA / "nowhere")
    q0, qd0 = np.zeros(7), np.zeros(7)
    plan = JointPlan(np.zeros(4), np.zeros(4), 0.1)
    with pytest.raises(ValueError, match="direction"):
        flight([0.0, 0.1], (q0, qd0), plan, BODY, direction=0)
    with pytest.raises(ValueError, match="plan"):
        flight([0.0, 0.1], (q0, qd0), JointPlan(np.ones(4), np.zeros(4), 0.1), BODY)


# --- regeneration -----------------------------------------------------------------------------
REGENERATED = "trial1"  # the quickest contact solve
# What the writers write: film.save_trial (both trial CSVs) "%d" frames and f"%.{decimals}f"
# time and coordinates; build.write_trial's state file "%.17g"; the JSON, json.dumps (every
# float in full, shortest round-trip) but horse.end_x_m, rounded to 6 decimals by build._meta.
RTOL = 1e-9  # closed-form arithmetic on the same numbers
# The contact solve (issue 25) is a sequence of stages, each stopping at its iteration limit
# or where it holds what the stages before it reached (vaultlib.synthetic.contact): on other
# arithmetic (make test-arith: NumPy's AVX2/AVX-512 kernels off) it ends at a neighbouring
# point of its near-flat set of solutions, the joints 0.65 mm and each state column 1.5 % of
# its largest magnitude away (the accelerations of the take-off row 4.5 %). Regeneration is
# checked to 1 mm and 8 % (the book reads the committed files, so what it shows does not move
# with the machine).
SEARCH = 0.08  # the contact solve's result, of its scale
REGEN_M = 1e-3  # m, the regenerated joints against the committed ones
_TRUTH = load_truth(REGENERATED, DATA)
_SOLVED = {
    ("horse", "end_x_m"): REGEN_M,
    ("reconstruction", "tuck_depth"): SEARCH * _TRUTH.lam,
    ("reconstruction", "contact_coef"): SEARCH * np.abs(_TRUTH.contact.coef).max(),
}
TOLERANCES = {
    f"{REGENERATED}.csv": dict(atol=REGEN_M, rtol=RTOL, exact=("frame",)),
    f"truth/{REGENERATED}.csv": dict(atol=REGEN_M, rtol=RTOL, exact=("frame",)),
    f"truth/state/{REGENERATED}.csv": dict(atol=0.0, rtol=RTOL, column_rtol=SEARCH),
    f"{REGENERATED}.json": dict(rtol=RTOL, atol=_SOLVED),
    f"truth/{REGENERATED}.json": dict(rtol=RTOL, atol=_SOLVED),
}
REPORT = "reconstruction.contact_solver"  # the solver's report in the truth's JSON
ZERO = FEASIBILITY  # the residuals a kept stage of the solve may leave (SI units, N)
BIT_IDENTICAL = "VAULTBOOK_BIT_IDENTICAL"


def _solver_versions() -> tuple[str, str]:
    import scipy

    return np.__version__, scipy.__version__


def _locked_versions() -> tuple[str, str]:
    """The numpy and scipy versions requirements.lock pins (what data/trials was written with)."""
    lock = (DATA.parents[1] / "requirements.lock").read_text().splitlines()
    pins = dict(
        line.split(" ")[0].split("==") for line in lock if line[:1].isalpha() and "==" in line
    )
    return pins["numpy"], pins["scipy"]


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    """data/trials' trial 1 written again into a fresh directory (~5-15 s: one full contact
    solve and both flights).

    Whatever the number of BLAS threads the caller allows (here 4, more than the two of
    tests/conftest.py): solve_contact runs on one, so data/trials does not depend on the
    machine's cores.
    """
    out = tmp_path_factory.mktemp("regenerated")
    with threadpool_limits(limits=4, user_api="blas"):
        write_trial(build_truth(REGENERATED, BODY), out, BODY)
    return out


def test_regeneration_matches_data_trials_within_the_solve_s_tolerance(regenerated):
    """Every file of trial 1 regenerated equals data/trials' number by number, on any machine,
    to the tolerance of the contact solve across arithmetic (``SEARCH``, ``REGEN_M``).

    Per file:

    * trial1.csv, truth/trial1.csv (``film.save_trial``, ``%.6f``): 1 mm + 1e-9 |x|; frame
      numbers (``%d``, never rounded) exactly;
    * truth/state/trial1.csv (``%.17g``): 8 % of each column's largest magnitude;
    * trial1.json, truth/trial1.json (``json.dumps``: floats in full): 1e-9 |x|; the contact
      coefficients and the tuck depth, results of the solve, to 8 % of their largest
      magnitude; 1 mm for ``horse.end_x_m``; keys, strings, booleans, null and list lengths
      equal;
    * in every CSV the header, the number of rows and every cell that is not a number equal.
    """
    report = json.loads((regenerated / f"truth/{REGENERATED}.json").read_text())
    report = report["reconstruction"]["contact_solver"]
    assert report["max_equality_residual"] < ZERO, report
    assert min(report["min_dynamics_margin"], report["min_bound_margin"]) > -ZERO, report
    if (versions := _solver_versions()) != (locked := _locked_versions()):
        pytest.skip(
            f"numpy/scipy {versions} are not the lock's {locked}: the staged solve (HiGHS and "
            "SLSQP in scipy) ends elsewhere in its near-flat set of solutions (under the "
            "lowest versions, up to 8 cm), so only its residuals are checked"
        )
    problems = []
    for rel, tolerance in TOLERANCES.items():
        compare = json_differences if rel.endswith(".json") else csv_differences
        problems += compare(regenerated / rel, DATA / rel, name=rel, **tolerance)
    # The solver's own report (iterations, messages, residuals of ~1e-13) is how this machine
    # got there, not the result: its counts and messages differ with the arithmetic (on other
    # SIMD kernels SLSQP's "cop" stage ends at its iteration limit, at the same solution).
    # Only its residuals are checked: every equality and inequality met to FEASIBILITY (1e-7).
    # data_sha256 (vaultlib.film.pair) is the hash of the CSV beside it, compared above number
    # by number: its digits move with the CSV's last written digit.
    problems = [p for p in problems if f"{REPORT}." not in p and "data_sha256" not in p]
    assert not problems, "regenerated (left) != data/trials (right):\n" + "\n".join(problems)


@pytest.mark.skipif(
    os.environ.get(BIT_IDENTICAL) != "1",
    reason=f"bit-identical regeneration holds only on the machine that wrote data/trials (same "
    f"CPU features, numpy SIMD kernels and BLAS, same package versions); {BIT_IDENTICAL}=1 "
    "says this is that machine. Elsewhere the tolerance test above compares the numbers",
)
def test_regeneration_is_bit_identical(regenerated):
    """On the machine that wrote data/trials, ``python -m vaultlib.synthetic`` rewrites it byte
    for byte (``make data`` leaves ``git status`` clean)."""
    for rel in TOLERANCES:
        assert (regenerated / rel).read_bytes() == (DATA / rel).read_bytes(), rel
