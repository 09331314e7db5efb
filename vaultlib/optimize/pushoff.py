"""One push-off problem, carried by every result: whose body, whose bounds, which reading.

The thesis's title is its method: every bound of the problem comes from one gymnast's own film.
A :class:`PushoffProblem` holds all that defines the optimization of one gymnast's push-off:

* the body (:class:`vaultlib.segments.BodyModel`: the segment lengths, masses and inertias
  the objective's mechanics use);
* the bounds (:class:`vaultlib.optimize.implicit.ProblemBounds`: Table IV.4's implicit bounds,
  Table IV.5's coefficient bounds, the contact time's range);
* the inputs (:class:`vaultlib.optimize.objective.PushoffInputs`: Table IV.6 and r);
* the reading of the impulse equations (``"physical"`` or ``"as_printed"``) and the objective
  (``"full"``, eq 34, or ``"penalties"``);
* where each came from (``source``: the thesis's tables, or which trials and which rule).

:meth:`PushoffProblem.thesis` is the thesis's own problem (its gymnast's body and tables);
:meth:`PushoffProblem.from_trials` derives every part from a set of trials
(:func:`vaultlib.optimize.constraints.derive_bounds`, the body of the reference trial's
subject). Every search takes one (:func:`vaultlib.optimize.multistart`,
:func:`vaultlib.optimize.reproduce_thesis`), and every result carries it (``.problem``), so the
limits, the simulation, the cues and the squad read the bounds, the inputs and the body of the
problem that was solved, never the thesis's by default.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field, fields, is_dataclass, replace

import numpy as np

from vaultlib.optimize import objective as obj
from vaultlib.optimize.implicit import ProblemBounds
from vaultlib.optimize.problem import OBJECTIVES
from vaultlib.segments import BodyModel, thesis_body

__all__ = ["PushoffProblem", "THESIS_SOURCE", "as_problem"]

THESIS_SOURCE = "the thesis's gymnast: Tables IV.4-IV.6 and the body of Tables IV.2-IV.3"


def _feed(h, value) -> None:
    """Feed a canonical form of value (dataclass, array, sequence, scalar) to hash h."""
    if is_dataclass(value):
        h.update(type(value).__name__.encode())
        for f in fields(value):
            h.update(f.name.encode())
            _feed(h, getattr(value, f.name))
    elif isinstance(value, np.ndarray):
        a = np.ascontiguousarray(value, dtype=float)
        h.update(repr(a.shape).encode() + a.tobytes())
    elif isinstance(value, tuple | list):
        h.update(b"(")
        for v in value:
            _feed(h, v)
        h.update(b")")
    else:
        h.update(repr(value).encode())


@dataclass(frozen=True, eq=False)
class PushoffProblem:
    """The optimization of one gymnast's push-off (see the module).

    Attributes
    ----------
    body : BodyModel
        The gymnast's body model.
    bounds : ProblemBounds
        Tables IV.4 and IV.5 and the contact time's range (s).
    inputs : PushoffInputs
        Table IV.6 (and r, m).
    formulation : {"physical", "as_printed"}
        Reading of the impulse equations.
    objective : {"full", "penalties"}
        Eq 34, or its penalties only.
    source : str
        Where the body, the bounds and the inputs came from, in words.
    gymnast : str
        Whose problem it is (a trial's subject, or ``"thesis"``).
    individual : IndividualBounds or None
        The derivation, with its tables in the thesis's layout (None for the thesis's).
    """

    body: BodyModel
    bounds: ProblemBounds
    inputs: obj.PushoffInputs
    formulation: str = "physical"
    objective: str = "full"
    source: str = THESIS_SOURCE
    gymnast: str = "thesis"
    individual: object = field(default=None, repr=False)

    def __post_init__(self):
        obj._check_formulation(self.formulation)
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {self.objective!r}")
        if not isinstance(self.body, BodyModel):
            raise TypeError(f"body must be a BodyModel, got {type(self.body).__name__}")
        if not isinstance(self.bounds, ProblemBounds):
            raise TypeError(f"bounds must be ProblemBounds, got {type(self.bounds).__name__}")
        if not isinstance(self.inputs, obj.PushoffInputs):
            raise TypeError(f"inputs must be PushoffInputs, got {type(self.inputs).__name__}")
        self.bounds.check()

    @classmethod
    def thesis(cls, *, formulation: str = "physical", objective: str = "full") -> PushoffProblem:
        """The thesis's problem: its gymnast's body (Tables IV.2-IV.3) and Tables IV.4-IV.6.

        Examples
        --------
        >>> p = PushoffProblem.thesis()
        >>> p.formulation, p.objective, p.gymnast, p.is_thesis
        ('physical', 'full', 'thesis', True)
        """
        return cls(thesis_body(), ProblemBounds.thesis(), obj.PushoffInputs.thesis(),
                   formulation, objective)  # fmt: skip

    @classmethod
    def from_trials(cls, trials, *, formulation: str = "physical", objective: str = "full",
                    **rules) -> PushoffProblem:  # fmt: skip
        """The problem of the gymnast of ``trials``: bounds, inputs and body from the film.

        Parameters
        ----------
        trials : sequence of Trial
            One gymnast's trials (at least one, each with its three phases).
        formulation, objective : str, keyword-only
            As for :class:`PushoffProblem`.
        **rules
            Options of :func:`vaultlib.optimize.constraints.derive_bounds` (``cutoff``,
            ``rtol``, ``am_pt``, ``omega_max``, ``r``, ``min_trials``).

        Returns
        -------
        PushoffProblem
            Its body is that of the reference trial's subject (:func:`vaultlib.film.body_for`),
            its ``individual`` the derivation, its ``source`` the trials and the rule.
        """
        from vaultlib.film import body_for
        from vaultlib.optimize.constraints import derive_bounds

        trials = list(trials)
        ib = derive_bounds(trials, **rules)
        ref = next(t for t in trials if t.name == ib.best_trial)
        subjects = sorted({str(t.meta.get("subject", "")) for t in trials} - {""})
        gymnast = ", ".join(subjects) if subjects else ref.name
        names = ", ".join(t.name for t in trials)
        source = (f"trials {names} (reference {ib.best_trial}): {ib.rule}; the body of "
                  f"{ib.best_trial}'s subject")  # fmt: skip
        return cls(body_for(ref), ib.bounds, ib.inputs, formulation, objective, source,
                   gymnast, ib)  # fmt: skip

    @property
    def is_thesis(self) -> bool:
        """Whether this is the thesis's own problem (its tables and body, any reading)."""
        parts = ("body", "bounds", "inputs")
        return self.source == THESIS_SOURCE and (
            self._digest(parts) == PushoffProblem.thesis()._digest(parts)
        )

    def digest(self) -> str:
        """SHA-256 (hex) of what defines the problem: body, bounds, inputs, reading, objective,
        source and gymnast (not the derivation's tables): equal problems, equal digests."""
        return self._digest(("body", "bounds", "inputs", "formulation", "objective", "source",
                             "gymnast"))  # fmt: skip

    def _digest(self, names) -> str:
        h = hashlib.sha256()
        for name in names:
            h.update(name.encode())
            _feed(h, getattr(self, name))
        return h.hexdigest()

    def smooth(self):
        """The problem as the gradient searches see it (scaled variables:
        :class:`vaultlib.optimize.local.SmoothProblem`)."""
        from vaultlib.optimize.local import smooth_problem

        return smooth_problem(self.bounds, formulation=self.formulation,
                              objective=self.objective, inputs=self.inputs,
                              body=self.body)  # fmt: skip

    def reading(self, formulation: str | None = None, objective: str | None = None):
        """The same gymnast's problem in another reading or with another objective."""
        return replace(self, formulation=formulation or self.formulation,
                       objective=objective or self.objective)  # fmt: skip


def as_problem(problem, *, objective: str | None = None, bounds=None, inputs=None,
               body=None) -> PushoffProblem:  # fmt: skip
    """A :class:`PushoffProblem` from what a search was given.

    ``problem`` is a PushoffProblem (``objective``, if given, replaces its objective) or a
    reading (``"physical"``, ``"as_printed"``), which means the thesis's problem in that reading,
    with ``bounds``, ``inputs`` or ``body`` in place of the thesis's where given (its
    ``source`` then says so). Bounds, inputs or a body beside a PushoffProblem are an error:
    the problem already has its own.
    """
    given = {k: v for k, v in (("bounds", bounds), ("inputs", inputs), ("body", body))
             if v is not None}  # fmt: skip
    if isinstance(problem, PushoffProblem):
        if given:
            raise ValueError(f"{', '.join(given)}: given beside a PushoffProblem, which has its "
                             "own (use dataclasses.replace on the problem)")  # fmt: skip
        return problem if objective is None else problem.reading(objective=objective)
    base = PushoffProblem.thesis(formulation=problem, objective=objective or "full")
    if not given:
        return base
    source = f"given {', '.join(given)}; the thesis's " + ", ".join(
        k for k in ("bounds", "inputs", "body") if k not in given
    )
    return replace(base, **given, source=source if len(given) < 3 else "given", gymnast="given")
