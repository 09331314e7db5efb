"""Stored and new notebook outputs compared number by number, at the precision each is written.

nbval compares every output exactly; on another processor the last bits of a floating-point
result differ, and so do the full-precision reprs of glued values. ``tools/nbval_executed.py``
runs :func:`compare_outputs` on the same sanitized outputs when nbval's exact comparison fails,
and the cell passes if it finds no difference:

- Each output text (every mime type nbval compares, and the streams) is split by
  :func:`tokenize` into numbers and the text between them. A number is a decimal with an
  optional sign (``-``, ``+`` or the Unicode minus), fraction and exponent, neither preceded by
  a letter, digit, underscore or ``.`` nor followed by a letter, digit or underscore:
  ``T_t30b5dcb551``, ``x5`` and ``row0_col1`` are text, and so are ``inf`` and ``nan``. The
  text between the numbers must be identical, and the count of numbers the same.
- The numbers of a glued value (an output whose metadata has ``scrapbook``) agree when
  ``|a - b| <= atol + rtol * max(|a|, |b|)``, with the tolerance of the output's ``vaultbook``
  metadata (the new output's, else the reference's; ``views.report.glue``), by default the
  kind "exact" of ``views.report.TOLERANCES``. A glued "count" is not compared (an integer
  on both sides), nor is a glued "path" (anything on both sides, its words included).
- Any other number written with 12 or more significant digits on either side (a
  full-precision repr) agrees within the kind "exact".
- A number written with fewer (a shown number: a table cell ``0.123``, ``12.5 %``) must be
  written with as many decimals, in the same notation, and be equal or one unit of its last
  written digit apart: a full-precision value within round-off of a rounding boundary can move
  the last shown digit by one, nothing else can.
- A number inside an HTML element of class ``vaultbook-count`` (``views.report.table``'s
  ``counts``) is a count: any integer on both sides.

Each comparison returns None when the outputs agree, else a reason naming the mime type, the
two numbers, their difference and what was allowed.
"""

from __future__ import annotations

import os
import re
from collections import defaultdict
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from decimal import Decimal

from vaultlib.views.report import COUNT_CLASS, TOLERANCES

# atomic: "1.5px" is text as a whole, never the number 1 followed by ".5px"
NUMBER = re.compile(r"(?<![\w.])(?>[-+\u2212]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?)(?!\w)")
COUNT_ELEMENT = re.compile(
    r"<(?P<tag>[A-Za-z][\w-]*)\s[^>]*?\bclass\s*=\s*(?P<q>[\"'])(?:[^\"']*\s)?"
    + re.escape(COUNT_CLASS)
    + r"(?:\s[^\"']*)?(?P=q)[^>]*>(?P<inner>.*?)</(?P=tag)\s*>",
    re.DOTALL,
)
FULL_PRECISION = 12  # significant digits from which a written number is a full-precision repr
CONTEXT = 40  # characters shown on each side of a difference of text


@dataclass(frozen=True)
class Number:
    """A number as written in an output, and whether it is a count (never compared)."""

    text: str
    count: bool = False

    @property
    def value(self) -> Decimal:
        return Decimal(self.text.replace("\u2212", "-"))

    @property
    def mantissa(self) -> str:
        return re.split("[eE]", self.text)[0].lstrip("+-\u2212")

    @property
    def significant(self) -> int:
        """Significant digits written (leading zeros excepted; at least 1)."""
        return max(len(self.mantissa.replace(".", "").lstrip("0")), 1)

    @property
    def decimals(self) -> int:
        """Digits written after the point (of the mantissa, in scientific notation)."""
        return len(self.mantissa.partition(".")[2])

    @property
    def scientific(self) -> bool:
        return "e" in self.text.lower()

    @property
    def integer(self) -> bool:
        return self.decimals == 0 and not self.scientific


@dataclass(frozen=True)
class Tolerance:
    """The tolerance of a glued value: ``rtol`` and ``atol`` None for a count."""

    kind: str
    rtol: float | None
    atol: float | None


EXACT = Tolerance("exact", *TOLERANCES["exact"])


def tokenize(text: str) -> tuple[list[str], list[Number]]:
    """Split a text into the text between its numbers and its numbers.

    Parameters
    ----------
    text : str
        An output's text (after nbval's sanitizer).

    Returns
    -------
    between : list of str
        The text before, between and after the numbers: one more than the numbers.
    numbers : list of Number
        The numbers in order; those inside an element of class ``vaultbook-count`` are counts.

    Examples
    --------
    >>> between, numbers = tokenize('<td id="T_t30b5dcb551_row0">-0.123</td> x5 1e-05')
    >>> between, [n.text for n in numbers]
    (['<td id="T_t30b5dcb551_row0">', '</td> x5 ', ''], ['-0.123', '1e-05'])
    """
    counted = [m.span("inner") for m in COUNT_ELEMENT.finditer(text)]
    between, numbers, end = [], [], 0
    for match in NUMBER.finditer(text):
        between.append(text[end : match.start()])
        count = any(a <= match.start() and match.end() <= b for a, b in counted)
        numbers.append(Number(match.group(), count=count))
        end = match.end()
    between.append(text[end:])
    return between, numbers


def compare_numbers(a: Number, b: Number, *, glued: Tolerance | None = None) -> str | None:
    """None if the reference's number ``a`` and the new ``b`` agree, else why not.

    Parameters
    ----------
    a, b : Number
        The reference's number and the new output's, at the same place of the same text.
    glued : Tolerance, optional, keyword-only
        The tolerance of a glued value; None for a number of any other output.

    Returns
    -------
    str or None
    """
    if glued is not None and glued.kind == "path":
        return None
    if a.count or b.count or (glued is not None and glued.rtol is None):
        if a.integer and b.integer:
            return None
        return f"{a.text} vs {b.text}: a count must be written as an integer on both sides"
    what = "glued value"
    if glued is None and max(a.significant, b.significant) >= FULL_PRECISION:
        glued, what = EXACT, "full-precision number"  # a repr: only round-off may differ
    if glued is not None:
        x, y = float(a.value), float(b.value)
        allowed = glued.atol + glued.rtol * max(abs(x), abs(y))
        if abs(x - y) <= allowed:
            return None
        return (
            f"{a.text} vs {b.text}: differ by {abs(x - y):.3g} > {allowed:.3g} allowed "
            f"({what}, kind {glued.kind!r}: rtol {glued.rtol:g}, atol {glued.atol:g})"
        )
    if (a.decimals, a.scientific) != (b.decimals, b.scientific):
        return f"{a.text} vs {b.text}: written with other decimals (a difference of text)"
    unit = min(Decimal(1).scaleb(n.value.as_tuple().exponent) for n in (a, b))
    step = abs(a.value - b.value)
    if step <= unit:
        return None
    return (
        f"{a.text} vs {b.text}: differ by {step} > {unit}, one unit of the last written digit "
        "(shown number)"
    )


def _snippet(text: str, at: int) -> str:
    return repr(text[max(at - CONTEXT, 0) : at + CONTEXT])


def compare_texts(
    reference: str, new: str, *, glued: Tolerance | None = None, key: str = "text"
) -> str | None:
    """None if two output texts agree number by number, else the first difference.

    Parameters
    ----------
    reference, new : str
        The stored output's text and the new one's (both sanitized).
    glued : Tolerance, optional, keyword-only
        The tolerance of a glued value's numbers; None for any other output.
    key : str, keyword-only
        The mime type (or stream name) the reason names.

    Returns
    -------
    str or None
    """
    if glued is not None and glued.kind == "path":
        return None  # one search path's value: the processor changes it, words included
    between_a, numbers_a = tokenize(reference)
    between_b, numbers_b = tokenize(new)
    offset_a = offset_b = 0
    for n, (text_a, text_b) in enumerate(zip(between_a, between_b, strict=False)):
        if text_a != text_b:
            at = len(os.path.commonprefix([text_a, text_b]))
            return (
                f"{key!r}: the text differs: {_snippet(reference, offset_a + at)} vs "
                f"{_snippet(new, offset_b + at)}"
            )
        if n < len(numbers_a) and n < len(numbers_b):
            reason = compare_numbers(numbers_a[n], numbers_b[n], glued=glued)
            if reason is not None:
                return f"{key!r}: {reason}"
            offset_a += len(text_a) + len(numbers_a[n].text)
            offset_b += len(text_b) + len(numbers_b[n].text)
    if len(numbers_a) != len(numbers_b):
        return f"{key!r}: {len(numbers_a)} numbers stored, {len(numbers_b)} new"
    return None


def tolerance(new: Mapping, reference: Mapping) -> Tolerance | None:
    """The tolerance of a glued output from its metadata (the new output's, else the
    reference's), None if the output is not glued.

    Raises
    ------
    ValueError
        If the metadata names a kind that ``views.report.TOLERANCES`` does not define.
    """
    if "scrapbook" not in new and "scrapbook" not in reference:
        return None
    spec = new.get("vaultbook") or reference.get("vaultbook") or {}
    kind = spec.get("kind", "exact")
    if kind not in TOLERANCES:
        raise ValueError(f"glued with the unknown tolerance kind {kind!r}")
    if TOLERANCES[kind] is None:
        return Tolerance(kind, None, None)
    rtol, atol = (spec.get(k) for k in ("rtol", "atol"))
    return Tolerance(
        kind,
        float(TOLERANCES[kind][0] if rtol is None else rtol),
        float(TOLERANCES[kind][1] if atol is None else atol),
    )


def flatten(outputs: Iterable[Mapping], *, skip: Iterable[str], sanitize: Callable | None = None):
    """nbval's view of a cell's outputs: for each key (a mime type of ``data``, a stream's name,
    ``ename``...), the values of the outputs in order, each with its output's metadata.

    Parameters
    ----------
    outputs : iterable of mapping
        The cell's outputs (streams already merged by name, as nbval merges them).
    skip : iterable of str, keyword-only
        The keys nbval does not compare (``metadata``, ``traceback``, ``image/png``...).
    sanitize : callable, optional, keyword-only
        nbval's sanitizer, applied to every value (it leaves other than text as it is).

    Returns
    -------
    dict of str to list of (value, metadata)
    """
    skip = set(skip)
    sanitize = sanitize or (lambda value: value)
    flat = defaultdict(list)
    for output in outputs:
        metadata = output.get("metadata") or {}
        if output.get("output_type") == "stream":
            output = {"output_type": "stream", output["name"]: output["text"]}
        for key, value in output.items():
            if key in skip:
                continue
            items = value.items() if key == "data" else [(key, value)]
            for name, item in items:
                if name not in skip:
                    flat[name].append((sanitize(item), metadata))
    return dict(flat)


def compare_outputs(
    reference: Iterable[Mapping],
    new: Iterable[Mapping],
    *,
    skip: Iterable[str],
    sanitize: Callable | None = None,
) -> str | None:
    """None if a cell's new outputs agree with its stored ones number by number, else one
    reason per disagreeing value.

    Parameters
    ----------
    reference, new : iterable of mapping
        The stored outputs and the new ones, streams merged by name.
    skip, sanitize : keyword-only
        As for :func:`flatten`: nbval's ``skip_compare`` and sanitizer.

    Returns
    -------
    str or None
        The reasons, one a line.
    """
    flat_a = flatten(reference, skip=skip, sanitize=sanitize)
    flat_b = flatten(new, skip=skip, sanitize=sanitize)
    if flat_a.keys() != flat_b.keys():
        return f"other output fields: {sorted(flat_a)} stored, {sorted(flat_b)} new"
    reasons = []
    for key, values_a in flat_a.items():
        values_b = flat_b[key]
        if len(values_a) != len(values_b):
            reasons.append(f"{key!r}: {len(values_a)} outputs stored, {len(values_b)} new")
            continue
        for (a, meta_a), (b, meta_b) in zip(values_a, values_b, strict=True):
            if a == b:
                continue
            if not (isinstance(a, str) and isinstance(b, str)):
                reasons.append(f"{key!r}: {a!r} vs {b!r}")
                continue
            try:
                glued = tolerance(meta_b, meta_a)
            except ValueError as err:
                reasons.append(f"{key!r}: {err}")
                continue
            reason = compare_texts(a, b, glued=glued, key=key)
            if reason is not None:
                reasons.append(reason)
    return "\n".join(reasons) or None
