"""Synthetic reconstruction of the thesis's three trials, with known truth (issue 3).

The film of the thesis is lost (REPRODUCTION-NOTES §1). Each trial is rebuilt as a motion of
the five-segment model (Table IV.2) that could have happened, sampled at 100 frames/s:

* preflight (the last ``PREFLIGHT_FRAMES`` frames before hand contact) and postflight (take-off
  to landing, TPSF): free flight, :mod:`vaultlib.synthetic.flight`;
* horse contact (THC): a push-off whose reaction on the hands pushes, with its centre of
  pressure under the hand (between the wrist and the fingertips, ``COP_RANGE``),
  :mod:`vaultlib.synthetic.contact`.

The contact solution's end states start both flights, so positions and velocities are
continuous at both events, and the state at hand contact / take-off gives the trial's Table
IV.1 values. The push-offs are solved to give back Table IV.5 too (issue 25): the thesis took
each coefficient's range over its three trials' fitted quintics, so
:func:`vaultlib.synthetic.pushoff.plan` first chooses which trial holds each range end and
splines that do (a mixed-integer programme), and the contact solve starts from them and pulls
each trial's fitted coefficients into its target intervals (``CONTACT_STAGES``: sequential
linear programmes, least squares on the intervals, then the smoothest motion that keeps what
was reached). Where Tables IV.1, IV.4 and IV.5 cannot hold together,
:mod:`vaultlib.synthetic.check` shows which and by how much. The digitized files add the error
model of :mod:`vaultlib.synthetic.noise`.
Files (public format "vaultbook-trial/1", written by :func:`vaultlib.film.save_trial`):
``data/trials/trialN.{csv,json}`` (digitized), ``data/trials/truth/trialN.{csv,json}``
(truth joints) and ``data/trials/truth/state/trialN.csv`` (the exact q, qdot, qddot).

Run ``python -m vaultlib.synthetic [--out DIR] [--trials trialN ...]`` to regenerate the files
(about 2-4 min per trial on a 2-core machine, dominated by the contact solve): bit for bit on
the machine that wrote them. On another processor the staged solve ends at a neighbouring point
of its near-flat set of solutions (within about 1 mm; ``tests/synthetic/test_build.py`` states
the tolerance), so the committed files, not a regeneration, are what the book reads; each
trial's wrist x at hand contact is given (:data:`SOLVER_OPTIONS`) to remove the one exactly
flat direction.

Choices the thesis leaves open (REPRODUCTION-NOTES §3, §7, §8)
--------------------------------------------------------------
* Frames: ``PREFLIGHT_FRAMES`` of preflight, THC x 100 frames of contact, TPSF x 100 + 1
  frames of postflight (take-off and landing frames both included); frame k at k / 100 s.
* HCM and DPSF follow from the take-off state (HCMTO + VVTO^2 / 2g, HVTO x TPSF) and differ
  from the printed ones; :func:`vaultlib.synthetic.check.table_iv1_check` shows both.
* No landing height is imposed: TPSF is matched, so the CM at the end of TPSF is where the
  ballistics put it (1.28, 1.61, 1.75 m; the ankles well above the floor for trials 2, 3):
  TPSF cannot have ended at foot contact with the floor for those trials.
* Postflight rotation: the tuck starts at take-off and its depth is solved so that the trunk
  turns 1.5 revolutions; when even the full tuck (whose speed Table IV.8's joint velocities
  limit) falls short, the full tuck is kept (trial 2: 1.490 revolutions). So tucked, the hips
  pass above the CM's peak, so the thesis's HJGD gives b < 0 where its table gives 0.071 m;
  :func:`vaultlib.synthetic.check.hip_height_study` shows that no shallower or later tuck
  that still turns the vault does better.
* Horse end x: the CM's x at take-off plus Table IV.1's DPSF - DJGD (the distance the judges
  measure from the end of the horse), each trial in its own film frame.
"""

from __future__ import annotations

import argparse
import time as _time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from vaultlib import film, thesis
from vaultlib import kinematics as kin
from vaultlib.constants import HORSE_HEIGHT, THESIS_FPS
from vaultlib.segments import BodyModel, thesis_body
from vaultlib.synthetic.contact import ContactMotion, clamped_knots, solve_contact
from vaultlib.synthetic.flight import JointPlan, flight
from vaultlib.synthetic.noise import SLOW_CUTOFF_HZ, TOTAL_M, WHITE_M, digitize
from vaultlib.synthetic.pushoff import PushoffPlan, plan

TRIALS = ("trial1", "trial2", "trial3")
SEEDS = {"trial1": 19861, "trial2": 19862, "trial3": 19863}  # digitizing-noise seeds
REFERENCE = "trial2"  # the thesis's best-judged vault, marked "reference": true in its metadata
PREFLIGHT_FRAMES = 20  # trial 2: 20 + 22 contact + 82 postflight (TPSF 0.81 s, both ends) = 124
PREFLIGHT_FADE = 0.10  # s over which the joint rates at hand contact fade, back in time
POSTFLIGHT_FADE = 0.05  # s over which the take-off joint rates fade
# Postflight joint plan, x4..x7 (elbow, shoulder, hip, knee). The tuck (5.5 kg m^2, inside
# Table IV.8) is taken as fast as Table IV.8's joint velocities allow (a quintic step of
# size d over T peaks at 1.875 d / T), held, and opened at the end of TPSF into a landing
# posture with bent hips and knees.
TUCK = np.array([-1.50, 2.90, 2.55, -2.25])  # tight tuck (rad)
LANDING = np.array([-0.80, 2.20, 1.50, -1.30])  # at the end of TPSF (rad)
TUCK_TIME = np.array([0.27, 0.34, 0.19, 0.24])  # s from take-off to the full tuck, per joint
OPEN_TIME = np.array([0.15, 0.15, 0.15, 0.15])  # s of opening before the end of TPSF
SOMERSAULTS = 1.5  # trunk rotation from take-off to landing (revolutions)
# solve_contact's options. wrist_x places each vault along the film's x axis (m), which the
# solve leaves free within Tables IV.5 and IV.8's ranges: where the solve without it had put
# it, rounded to the millimetre, so that the solution is unique and does not depend on the
# processor's last bits.
SOLVER_OPTIONS = {
    "trial1": {"wrist_x": 2.730},
    "trial2": {"wrist_x": 2.768},
    "trial3": {"wrist_x": 2.773},
}
N_COEF = 14  # B-spline coefficients per coordinate of the push-off
# The centre of pressure lies under the hand: from the wrist (0) to the fingertips, which point
# forward (+x) on the horse. 0.19 m is an adult male hand (0.108 of a 1.75 m stature, Drillis
# and Contini); the solve keeps it 1 cm short of the fingertips.
HAND_LENGTH = 0.19
COP_RANGE = (0.0, HAND_LENGTH - 0.01)
# the horse's least push (body weights) at the collocation points of the first half of the
# contact: without it the reaction touches zero at those points just after hand contact and
# pulls (by up to 2 % of the body weight) between them
PUSH_FLOOR = 0.03
CONTACT_ITERATIONS = 300  # per stage of the solve: phase one (SLP), then smoothness (SLSQP)
# phase one (L1 steps, then least squares on Table IV.5, then L1 again), then smoothness
CONTACT_STAGES = ("slp", "pushoff", "slp", "hard")
STATE_COLUMNS = tuple(f"x{i}{d}" for d in ("", "dot", "ddot") for i in range(1, 8))


@dataclass(frozen=True)
class TruthTrial:
    """The noise-free motion of one trial.

    Attributes
    ----------
    name : str
    time : ndarray, shape (n,)
        Film time (s), frame k at k / fps.
    q, qd, qdd : ndarray, shape (n, 7)
        Generalized coordinates, rates and accelerations (SI).
    events : dict
        ``hand_contact``, ``takeoff``, ``landing`` -> row index.
    contact : ContactMotion
        The contact-phase splines (time from hand contact).
    lam : float
        Tuck depth (0..1 of ``TUCK``) that turns the body ``SOMERSAULTS`` in the postflight.
    """

    name: str
    time: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    events: dict
    contact: ContactMotion
    lam: float


def targets(name: str) -> dict:
    """Table IV.1's values (SI, rad) of trial ``name`` ("trial1", "trial2" or "trial3")."""
    if name not in TRIALS:
        raise ValueError(f"trial name must be one of {TRIALS}, got {name!r}")
    col = f"trial_{name[-1]}"
    t = thesis.table("IV.1")
    return {k: float(t.loc[k, col]) for k in t.index}


_PLAN: dict = {}


def pushoff_plan() -> PushoffPlan:
    """Which trial holds each end of Table IV.5's ranges (:mod:`vaultlib.synthetic.pushoff`),
    solved once per process."""
    if "plan" not in _PLAN:
        _PLAN["plan"] = plan([targets(n)["THC"] for n in TRIALS], n_coef=N_COEF)
    return _PLAN["plan"]


def _postflight_plan(qc, qdc, duration: float, lam: float, delay: float = 0.0) -> JointPlan:
    tuck = lam * (TUCK - qc[3:])
    steps = []
    for j in range(4):
        unit = np.zeros(4)
        unit[j] = 1.0
        steps.append((delay, delay + TUCK_TIME[j], tuck[j] * unit))
        steps.append((duration - OPEN_TIME[j], duration, (LANDING[j] - qc[3 + j] - tuck[j]) * unit))
    return JointPlan(qc[3:].copy(), qdc[3:].copy(), POSTFLIGHT_FADE, tuple(steps))


def postflight_motion(
    takeoff: tuple[np.ndarray, np.ndarray], s, body: BodyModel, *, lam: float,
    delay: float = 0.0, rtol: float = 1e-12,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The postflight of the reconstruction from a take-off state.

    Parameters
    ----------
    takeoff : (q, qdot), each shape (7,)
        The state at take-off (SI).
    s : array_like, shape (n,)
        Times from take-off (s), the last one the end of TPSF.
    body : BodyModel
    lam : float, keyword-only
        Tuck depth, 0..1 of ``TUCK``.
    delay : float, keyword-only
        Time (s) after take-off at which the tuck starts (the committed trials: 0).
    rtol : float, keyword-only
        The integrator's relative tolerance.

    Returns
    -------
    q, qd, qdd : ndarray, shape (n, 7)
    """
    qc, qdc = takeoff
    s = np.asarray(s, dtype=float)
    joint_plan = _postflight_plan(qc, qdc, float(s[-1]), lam, delay)
    return flight(s, (qc, qdc), joint_plan, body, rtol=rtol)


def trunk_turns(q) -> float:
    """The trunk's rotation (revolutions, forward positive) from the first row of ``q`` (n, 7)
    to its last."""
    theta = kin.segment_angles(q)[:, 2]
    return float(theta[-1] - theta[0]) / (2 * np.pi)


def build_truth(name: str, body: BodyModel | None = None, **solver_options) -> TruthTrial:
    """Solve the contact phase and both flights of trial ``name``; see the module docstring.

    ``solver_options`` go to :func:`vaultlib.synthetic.contact.solve_contact` (the committed
    files use its defaults).
    """
    body = thesis_body() if body is None else body
    tg = targets(name)
    dt = 1.0 / THESIS_FPS
    n_contact, n_post = round(tg["THC"] / dt), round(tg["TPSF"] / dt)
    trial = TRIALS.index(name)
    pushoff = pushoff_plan()
    start = ContactMotion(tg["THC"], clamped_knots(tg["THC"], N_COEF), pushoff.start[trial], {})
    options = {
        "n_coef": N_COEF,
        "cop": COP_RANGE,
        "bounds": "grid",
        "stages": CONTACT_STAGES,
        "pushoff": pushoff.targets(trial),
        "start": start,
        "maxiter": CONTACT_ITERATIONS,
        "push_floor": PUSH_FLOOR,
    }
    contact = solve_contact(tg, body, **{**options, **SOLVER_OPTIONS[name], **solver_options})
    tc = n_contact * dt
    q0, qd0, _ = (a[0] for a in contact.state(0.0))
    qc, qdc, _ = (a[0] for a in contact.state(tc))
    # preflight, integrated backwards from hand contact
    s_pre = dt * np.arange(1, PREFLIGHT_FRAMES + 1)
    plan = JointPlan(q0[3:].copy(), -qd0[3:], PREFLIGHT_FADE)
    pre = [a[::-1] for a in flight(s_pre, (q0, qd0), plan, body, direction=-1)]
    # contact frames
    mid = contact.state(dt * np.arange(n_contact))
    # postflight: the tuck depth that turns the trunk SOMERSAULTS revolutions
    s_post = dt * np.arange(n_post + 1)

    def excess(lam):
        q = postflight_motion((qc, qdc), s_post, body, lam=lam, rtol=1e-9)[0]
        return trunk_turns(q) - SOMERSAULTS

    lam = 1.0 if excess(1.0) <= 0 else brentq(excess, 0.2, 1.0, xtol=1e-10)
    post = postflight_motion((qc, qdc), s_post, body, lam=lam)
    q, qd, qdd = (np.concatenate([pre[k], mid[k], post[k]]) for k in range(3))
    events = {"hand_contact": PREFLIGHT_FRAMES, "takeoff": PREFLIGHT_FRAMES + n_contact,
              "landing": PREFLIGHT_FRAMES + n_contact + n_post}  # fmt: skip
    return TruthTrial(name, dt * np.arange(len(q)), q, qd, qdd, events, contact, float(lam))


def _meta(truth: TruthTrial, *, is_truth: bool, body: BodyModel) -> dict:
    tg = targets(truth.name)
    cm_to = kin.center_of_mass(truth.q[truth.events["takeoff"]], body)
    kind = "noise-free truth" if is_truth else "digitized (truth + digitizing error)"
    recon = {
        "seed": SEEDS[truth.name],
        "noise": {"white_m": WHITE_M, "total_m": TOTAL_M, "slow_cutoff_hz": SLOW_CUTOFF_HZ},
        "tuck_depth": truth.lam,
        "horse_end_rule": "x_cm at take-off + (DPSF - DJGD) of Table IV.1",
    }
    if is_truth:
        recon["contact_knots"] = truth.contact.knots.tolist()
        recon["contact_coef"] = truth.contact.coef.tolist()
        recon["contact_solver"] = truth.contact.info
    return {
        "synthetic": True,
        "truth": is_truth,
        "description": f"SYNTHETIC RECONSTRUCTION of thesis trial {truth.name[-1]} (Gervais 1986), "
        f"{kind}; see vaultlib.synthetic",
        "subject_mass_kg": body.total_mass,
        "segment_lengths_m": body.length.tolist(),
        "horse": {
            "height_m": HORSE_HEIGHT,
            "end_x_m": round(float(cm_to[0]) + tg["DPSF"] - tg["DJGD"], 6),
        },  # fmt: skip
        "reconstruction": recon,
    } | ({"reference": True} if truth.name == REFERENCE else {})


def write_trial(truth: TruthTrial, out: Path, body: BodyModel) -> None:
    """Write the truth, its exact state and the digitized version of one trial under ``out``."""
    joints = kin.q_to_joints(truth.q, body)
    frames = np.arange(len(truth.time))
    for directory, is_truth in ((out / "truth", True), (out, False)):
        xy = joints if is_truth else digitize(joints, np.random.default_rng(SEEDS[truth.name]))
        trial = film.Trial(truth.name, truth.time, xy, frames, truth.events, THESIS_FPS,
                           _meta(truth, is_truth=is_truth, body=body))  # fmt: skip
        film.save_trial(trial, directory, stem=truth.name, overwrite=True)  # regenerates
    state = np.column_stack([truth.time, truth.q, truth.qd, truth.qdd])
    (out / "truth" / "state").mkdir(parents=True, exist_ok=True)
    np.savetxt(out / "truth" / "state" / f"{truth.name}.csv", state, fmt="%.17g", delimiter=",",
               header=",".join(("time",) + STATE_COLUMNS), comments="")  # fmt: skip


def load_truth(name: str, directory=None) -> TruthTrial:
    """Read a trial's truth back (state file + truth metadata) without solving anything."""
    base = Path(directory) if directory is not None else film.data_dir()
    path = base / "truth" / "state" / f"{name}.csv"
    if not path.is_file():
        raise ValueError(f"truth state file {path} not found; run python -m vaultlib.synthetic")
    state = np.loadtxt(path, delimiter=",", skiprows=1)
    trial = film.load_trial(base / "truth" / f"{name}.json")
    recon = trial.meta["reconstruction"]
    knots, coef = np.array(recon["contact_knots"]), np.array(recon["contact_coef"])
    contact = ContactMotion(float(knots[-1]), knots, coef, {})
    q, qd, qdd = state[:, 1:8], state[:, 8:15], state[:, 15:22]
    return TruthTrial(name, state[:, 0], q, qd, qdd, dict(trial.events), contact,
                      float(recon["tuck_depth"]))  # fmt: skip


def data_tags(trials, truths) -> frozenset[str]:
    """What kind of data the chapters read, as the tags the book's pages are conditioned on.

    ``"truth"`` when every trial has its noise-free truth (the sections that measure errors
    against truth apply); ``"default_data"`` when the trials are this package's
    reconstruction of the thesis's trials (synthetic, with their ``reconstruction`` metadata,
    as in ``data/trials/``) *with* their truth: the sentences written about it apply, and the
    book's headline optimum is the thesis's problem. The same trials copied without their
    ``truth/`` folder are a user's film like any other (the book then optimizes their own
    problem, as it would anyone's). A user's own film has neither tag.
    """
    trials = list(trials)
    tags = set()
    if trials and all(t.name in truths for t in trials):
        tags.add("truth")
    if "truth" in tags and all(t.meta.get("synthetic") is True and "reconstruction" in t.meta
                               and t.name in TRIALS for t in trials):  # fmt: skip
        tags.add("default_data")
    return frozenset(tags)


def main(argv=None) -> None:
    """Command line: regenerate every synthetic trial file."""
    parser = argparse.ArgumentParser(prog="python -m vaultlib.synthetic", description=__doc__)
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[2] / "data"
                        / "trials", help="output directory (default data/trials)")  # fmt: skip
    parser.add_argument("--trials", nargs="*", default=list(TRIALS), choices=TRIALS)
    args = parser.parse_args(argv)
    body = thesis_body()
    for name in args.trials:
        start = _time.perf_counter()
        truth = build_truth(name, body)
        write_trial(truth, args.out, body)
        info = truth.contact.info
        print(f"{name}: {_time.perf_counter() - start:.1f} s, tuck depth {truth.lam:.4f}, "
              f"equality residual {info['max_equality_residual']:.1e}, dynamics margin "
              f"{info['min_dynamics_margin']:.1e}")  # fmt: skip
