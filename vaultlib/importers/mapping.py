"""Which of a tool's point names is which joint: suggestions in English and French.

Names are compared as lower-case ASCII words (accents dropped: "Épaule" -> "epaule"), so
"Body/Épaule G", "left_shoulder" and "LeftShoulder" all name a shoulder. When both sides are
present the left one is chosen (the thesis digitized the left side). A hand point ("hand",
"main") stands in for a missing wrist, with a warning.
"""

from __future__ import annotations

import re
import unicodedata
import warnings

from vaultlib.film import checks
from vaultlib.film.checks import TrialFormatError
from vaultlib.segments import JOINT_NAMES

# Normalised (lower case, no accents) names of each joint, English and French.
SYNONYMS = {
    "wrist": ("wrist", "poignet"),
    "elbow": ("elbow", "coude"),
    "shoulder": ("shoulder", "epaule"),
    "hip": ("hip", "hanche"),
    "knee": ("knee", "genou"),
    "ankle": ("ankle", "cheville"),
}
FALLBACK = {"wrist": ("hand", "main")}  # used, with a warning, when no wrist point exists
LEFT = ("left", "gauche", "l", "g")
RIGHT = ("right", "droite", "droit", "r", "d")


def _words(name: str) -> list[str]:
    """Lower-case ascii words of a point name: 'Body/Épaule_G' -> ['body', 'epaule', 'g']."""
    ascii_ = unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode().lower()
    words = re.split(r"[^a-z0-9]+", ascii_)
    out = []
    for w in words:  # split glued sides: 'leftwrist', 'lwrist' stay as they are unless known
        for side in ("left", "right", "gauche", "droite"):
            if w.startswith(side) and len(w) > len(side):
                out += [side, w[len(side) :]]
                break
            if w.endswith(side) and len(w) > len(side):
                out += [w[: -len(side)], side]
                break
        else:
            out.append(w)
    return [w for w in out if w]


def _side(words: list[str]) -> str | None:
    if any(w in LEFT for w in words):
        return "left"
    if any(w in RIGHT for w in words):
        return "right"
    return None


def _candidates(names, keys) -> list[str]:
    found = [n for n in names if any(k in _words(n) for k in keys)]
    if len(found) > 1:  # the thesis digitized the left side
        left = [n for n in found if _side(_words(n)) == "left"]
        found = left or found
    return found


def suggest_mapping(names) -> dict[str, str]:
    """Suggest which of the tool's point names is each joint (English or French names).

    Parameters
    ----------
    names : sequence of str
        The point names of the export (e.g. ``"Body/Poignet"``, ``"left_wrist"``).

    Returns
    -------
    dict
        Joint name -> point name, for the joints that one name (the left-side one when both
        sides are present) matches; ambiguous or unmatched joints are left out. A hand point
        (``hand``, ``main``) is suggested as the wrist, with a warning, when no wrist exists.

    Examples
    --------
    >>> suggest_mapping(["Poignet", "Coude", "Épaule", "Hanche", "Genou", "Cheville"])["shoulder"]
    'Épaule'
    """
    names = [str(n) for n in names]
    out = {}
    for joint, keys in SYNONYMS.items():
        found = _candidates(names, keys)
        if not found and joint in FALLBACK:
            found = _candidates(names, FALLBACK[joint])
            if len(found) == 1:
                warnings.warn(
                    f"no wrist point: using the hand point {found[0]!r} as the wrist; the "
                    "forearm + hand segment then ends at the hand, not the wrist",
                    UserWarning,
                    stacklevel=2,
                )
        if len(found) == 1:
            out[joint] = found[0]
    return out


def resolve_mapping(names: tuple, mapping, source: str) -> dict[str, str]:
    """Joint -> point name, from the user's mapping (either direction) and the suggestions."""
    given = dict(mapping or {})
    if given and not set(given) <= set(JOINT_NAMES) and set(given.values()) <= set(JOINT_NAMES):
        given = {v: k for k, v in given.items()}  # {tool name: joint} -> {joint: tool name}
    for joint, name in given.items():
        if joint not in JOINT_NAMES:
            raise ValueError(
                f"mapping: unknown joint {joint!r}{checks.closest(joint, JOINT_NAMES)}; the joints "
                f"are {', '.join(JOINT_NAMES)}"
            )
        if name not in names:
            raise TrialFormatError(
                f"{source}: mapping: no point named {name!r} (for {joint})"
                f"{checks.closest(name, names)}; the file's point names are: "
                + ", ".join(map(repr, names))
            )
    with warnings.catch_warnings():
        if "wrist" in given:
            warnings.simplefilter("ignore")
        resolved = {**suggest_mapping(names), **given}
    missing = [j for j in JOINT_NAMES if j not in resolved]
    if missing:
        raise TrialFormatError(
            f"{source}: cannot map joint(s) {', '.join(missing)} to a point of the file; the "
            f"file's point names are: {', '.join(map(repr, names))}. Pass mapping="
            "{'" + missing[0] + "': '<point name>', ...} (command line: --joint "
            f"{missing[0]}=NAME)"
        )
    used = [resolved[j] for j in JOINT_NAMES]
    for name in used:
        if used.count(name) > 1:
            both = [j for j in JOINT_NAMES if resolved[j] == name]
            raise TrialFormatError(f"{source}: point {name!r} is mapped to {both}: one joint each")
    return resolved
