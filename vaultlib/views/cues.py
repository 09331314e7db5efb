"""Coaching cues for any gymnast: the optimum's take-off against the film's, no larger than the
evidence.

A cue is a change of one take-off variable from the reference trial, as measured from the film,
to the optimum of the gymnast's problem. The film's value carries its digitizing error; its
spread is the standard deviation of that variable over the Monte Carlo realisations of chapter 1
(:func:`vaultlib.assessment.monte_carlo`). The optimum is a model's value, without that error, so
the change is only as certain as the film's measurement: a change within :data:`EVIDENCE` times
the spread is not given as a cue, and every cue quotes its spread. :func:`cues` returns the
table (one row a variable, given or not, and why) and :func:`cue_text` the list a page prints.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from vaultlib.views import decide

__all__ = [
    "EVIDENCE",
    "FLAT_PENALTY",
    "CUES",
    "Cue",
    "cues",
    "cue_text",
    "film_spread",
    "flat_directions",
]

EVIDENCE = 2.0  # a change must exceed this many standard deviations of the film's value
FLAT_PENALTY = 1e-8  # J: P(AM) at or below this, the angular momentum is a flat direction


@dataclass(frozen=True)
class Cue:
    """How one take-off variable becomes a coach's words.

    ``action`` names what to do, with ``{more}``/``{less}`` filled by the direction words;
    ``scale`` converts the variable's SI unit to the unit quoted (``unit``).
    """

    variable: str
    action: str
    more: str
    less: str
    unit: str
    scale: float = 1.0
    decimals: int = 2


CUES = (
    Cue("VVTO", "Leave the horse going up {dir}", "faster", "slower", "m/s"),
    Cue("HVTO", "Leave the horse moving forward {dir}", "faster", "slower", "m/s"),
    Cue("HCMTO", "Leave from a {dir} centre of mass", "higher", "lower", "cm", 100.0, 1),
    Cue("AMPSF", "Take {dir} spin off the horse", "more", "less", "kg m²/s", -1.0, 1),
)  # AMPSF is negative for a forward salto: more spin is a more negative value (scale -1)


def film_spread(trial, *, n: int = 200, seed: int = 0) -> pd.Series:
    """Standard deviation of each Table III.1 variable of ``trial`` over ``n`` realisations of
    the book's digitizing error added to its film (:func:`vaultlib.assessment.monte_carlo` with
    :func:`vaultlib.synthetic.noise.digitize`): the measured film is perturbed, with or without
    a truth, so a trial gives the same spread in any build."""
    from vaultlib import assessment
    from vaultlib.synthetic.noise import digitize

    return assessment.monte_carlo(trial, digitize, n=n, seed=seed).std()


def flat_directions(result) -> frozenset[str]:
    """The cue variables along which the optimum ``result`` (a PushoffResult) is flat.

    The angular momentum enters eq 34 only through its penalty (eq 32), which is zero inside
    its band and at its edges: there J does not change when the angular momentum moves into the
    band, so the optimum's value is one of many equally good ones and no cue. Only a penalty
    that binds (P(AM) above :data:`FLAT_PENALTY`, an excess beyond the band of 1e-4 kg m^2/s or
    more; a search ends either near zero or well above) makes the angular momentum a
    determined quantity.
    """
    return frozenset({"AMPSF"} if float(result.terms.p_am) <= FLAT_PENALTY else ())


def cues(optimum: pd.Series, film: pd.Series, spread: pd.Series, *,
         flat=frozenset(), truth: pd.Series | None = None) -> pd.DataFrame:  # fmt: skip
    """The cues of an optimum for the gymnast of a film-measured reference trial.

    Parameters
    ----------
    optimum : pandas.Series
        Table IV.7's variables at the optimum (SI units: m, m/s, kg m^2/s).
    film : pandas.Series
        The reference trial's values as measured from the film (:func:`vaultlib.assessment.
        assess`).
    spread : pandas.Series
        Standard deviation of each measured value over the Monte Carlo realisations of the
        digitizing error (same units; :func:`film_spread`).
    flat : set of str, keyword-only
        Variables along which the optimum is flat (:func:`flat_directions`): never cues.
    truth : pandas.Series, optional, keyword-only
        The reference trial's true values, where the data has them (the synthetic
        reconstruction): each cue then also quotes the change against the true motion, and
        the table gives the film's bias.

    Returns
    -------
    pandas.DataFrame
        One row a variable of :data:`CUES`: ``change`` (optimum - film, in the quoted unit and
        direction), ``spread`` (the same unit, >= 0), ``ratio`` (|change| / spread), ``given``
        (ratio > :data:`EVIDENCE`, with the margin of :mod:`vaultlib.views.decide`), ``unit``
        and ``text`` (the cue's sentence, or why it is not given); with ``truth``, also
        ``change against truth`` (optimum - truth) and ``film bias`` (film - truth).

    Raises
    ------
    ValueError
        If a variable is missing, not finite, or its spread is not positive.
    """
    rows = {}
    for c in CUES:
        given_series = (("optimum", optimum), ("film", film), ("spread", spread))
        for name, s in given_series + ((("truth", truth),) if truth is not None else ()):
            if c.variable not in s.index or not np.isfinite(float(s[c.variable])):
                raise ValueError(f"cues: {name} has no finite {c.variable}")
        sd = abs(c.scale) * float(spread[c.variable])
        if not sd > 0:
            raise ValueError(f"cues: the spread of {c.variable} must be positive, got {sd}")
        change = c.scale * (float(optimum[c.variable]) - float(film[c.variable]))
        true = None if truth is None else float(truth[c.variable])
        truth_cols = {} if truth is None else {
            "change against truth": c.scale * (float(optimum[c.variable]) - true),
            "film bias": c.scale * (float(film[c.variable]) - true),
        }  # fmt: skip
        flat_here = c.variable in flat
        given = not flat_here and decide.above(abs(change), EVIDENCE * sd,
                                               what=f"the cue on {c.variable}")  # fmt: skip
        words = c.more if change > 0 else c.less
        amount = f"{abs(change):.{c.decimals}f} {c.unit}"
        spread_words = f"± {sd:.{c.decimals}f} {c.unit}"
        if flat_here:
            text = (f"No cue on {c.variable}: the optimum is flat along it (any value in its "
                    "band is as good), so its value at the optimum is one of many")  # fmt: skip
        elif given:
            text = (f"{c.action.format(dir=words)}: {amount} {words} than the film "
                    f"({spread_words}, the film's spread)")  # fmt: skip
            if truth is not None:
                text += "; " + _against_truth(c, truth_cols["change against truth"])
        else:
            text = (f"No cue on {c.variable}: the optimum differs from the film by {amount}, "
                    f"within {EVIDENCE:g} times the film's spread ({spread_words})")  # fmt: skip
        rows[c.variable] = {"change": change, "spread": sd, "ratio": abs(change) / sd,
                            "given": given, "unit": c.unit, "text": text} | truth_cols  # fmt: skip
    return pd.DataFrame.from_dict(rows, orient="index")


def _against_truth(c: Cue, change: float) -> str:
    """The cue's change measured from the true motion (optimum - truth, quoted unit), in words."""
    sign = decide.sign(change, what=f"the change of {c.variable} from the truth",
                       atol=10.0 ** -(c.decimals + 3))  # fmt: skip
    return (
        f"against the true motion {abs(change):.{c.decimals}f} {c.unit} "
        f"{c.more if sign > 0 else c.less}"
    )


def cue_text(table: pd.DataFrame, *, inline: bool = False) -> str:
    """The given cues of :func:`cues` as a numbered Markdown list, then one sentence naming
    those the evidence does not support (or saying that none is given).

    ``inline=True`` gives the same sentences as one paragraph, "(1) ...; (2) ....", for a page
    that pastes text from another page (``{glue:text}`` cannot paste a Markdown list there).
    """
    given = table[table["given"].astype(bool)]
    held = table.index[~table["given"].astype(bool)]
    reasons = "; ".join(f"{v} ({table.loc[v, 'text'].split(': ', 1)[1]})" for v in held)
    tail = [f"Not given as cues: {reasons}."] if len(held) else []
    if not len(given):
        head = ["No change of the take-off exceeds the film's spread enough to be a cue."]
    elif inline:
        head = ["; ".join(f"({i}) {t}" for i, t in enumerate(given["text"], start=1)) + "."]
    else:
        head = [f"{i}. {t}." for i, t in enumerate(given["text"], start=1)]
    if inline:
        return " ".join(head + tail)
    return "\n".join(head + ([""] + tail if tail else []))
