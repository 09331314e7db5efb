"""The thesis's redigitizing study, simulated with the book's digitizing-error model.

The thesis digitized seven randomly chosen frames of its film a second time and reported the
mean error between the two digitizations, 1.305 cm (s = 0.659 cm; ch. IV.A). Read here as the
distance between the two digitized positions of each joint on those frames (7 frames x 6
joints = 42 distances), :func:`simulate_study` repeats that study many times on a true motion:
each study digitizes the same film twice with :func:`vaultlib.synthetic.noise.digitize`, the
part of the error fixed on the film (:func:`~vaultlib.synthetic.noise.slow_part`) shared by
both, the rest drawn anew, and measures the distances at seven random frames. With
``same_film=False`` both digitizations draw every part anew (the earlier reading, in which a
second digitization repeated nothing).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vaultlib.synthetic.noise import REDIGITIZED_FRAMES, digitize, slow_part

__all__ = ["RedigitizingStudy", "redigitize", "simulate_study"]


@dataclass(frozen=True)
class RedigitizingStudy:
    """Many simulated redigitizing studies.

    Attributes
    ----------
    means, sds : ndarray, shape (studies,)
        Each study's mean distance (m) between the two digitizations and its standard
        deviation (m, ``ddof=1``) over its points.
    frames : int
        Frames redigitized per study.
    points : int
        Distances per study (frames x joints).
    """

    means: np.ndarray
    sds: np.ndarray
    frames: int
    points: int

    @property
    def mean(self) -> float:
        """The mean distance (m) over all studies."""
        return float(self.means.mean())

    @property
    def sd(self) -> float:
        """The mean over studies of a study's standard deviation (m)."""
        return float(self.sds.mean())

    def range_of_mean(self, level: float = 0.9) -> tuple[float, float]:
        """The central ``level`` range (m) of one study's mean distance."""
        tail = 100 * (1 - level) / 2
        lo, hi = np.percentile(self.means, [tail, 100 - tail])
        return float(lo), float(hi)

    def range_of_sd(self, level: float = 0.9) -> tuple[float, float]:
        """The central ``level`` range (m) of one study's standard deviation."""
        tail = 100 * (1 - level) / 2
        lo, hi = np.percentile(self.sds, [tail, 100 - tail])
        return float(lo), float(hi)


def redigitize(
    truth_joints,
    rng: np.random.Generator,
    *,
    fs: float,
    frames: int = REDIGITIZED_FRAMES,
    same_film: bool = True,
    **model,
) -> np.ndarray:
    """One redigitizing study: the distances (m) between two digitizations of the same frames.

    Parameters
    ----------
    truth_joints : array_like, shape (n, 6, 2)
        True joint positions (m), time along axis 0; n >= ``frames``.
    rng : numpy.random.Generator
        Source of the random draws (the errors, then the frames).
    fs : float, keyword-only
        Frame rate (frames/s).
    frames : int, keyword-only
        Frames chosen at random (without replacement) and digitized twice.
    same_film : bool, keyword-only
        True: both digitizations share the part of the error fixed on the film; False: each
        draws it anew.
    **model
        The error model's options ``white``, ``total``, ``slow_cutoff`` (m, m, Hz) of
        :func:`vaultlib.synthetic.noise.digitize` (default: the book's model).

    Returns
    -------
    ndarray, shape (frames * 6,)
        Distance (m) between the two digitized positions of each joint on each chosen frame.
    """
    x = np.asarray(truth_joints, dtype=float)
    if x.ndim != 3 or x.shape[1:] != (6, 2) or len(x) < frames:
        raise ValueError(f"truth_joints must have shape (n >= {frames}, 6, 2), got {x.shape}")
    unknown = set(model) - {"white", "total", "slow_cutoff"}
    if unknown:
        raise TypeError(f"redigitize: unknown options {sorted(unknown)}")
    model = {"fs": fs, **model}
    film = slow_part(len(x), rng, **model) if same_film else None
    first = digitize(x, rng, film_error=film, **model)
    second = digitize(x, rng, film_error=film, **model)
    chosen = rng.choice(len(x), size=frames, replace=False)
    return np.linalg.norm(first[chosen] - second[chosen], axis=-1).ravel()


def simulate_study(
    truth_joints, *, fs: float, studies: int = 2000, seed: int = 0, **options
) -> RedigitizingStudy:
    """``studies`` independent redigitizing studies of the same true motion.

    Parameters
    ----------
    truth_joints : array_like, shape (n, 6, 2)
        True joint positions (m).
    fs : float, keyword-only
        Frame rate (frames/s).
    studies : int, keyword-only
        Number of studies (>= 2).
    seed : int, keyword-only
        Seed of ``numpy.random.default_rng``, drawn once for all studies.
    **options
        Options of :func:`redigitize` (``frames``, ``same_film``, the error model).

    Returns
    -------
    RedigitizingStudy

    Examples
    --------
    >>> truth = np.zeros((50, 6, 2))
    >>> study = simulate_study(truth, fs=100.0, studies=400)
    >>> bool(abs(study.mean - 0.01305) < 0.0005)
    True
    """
    if studies < 2:
        raise ValueError(f"studies must be >= 2, got {studies}")
    rng = np.random.default_rng(seed)
    runs = np.array([redigitize(truth_joints, rng, fs=fs, **options) for _ in range(studies)])
    return RedigitizingStudy(
        means=runs.mean(axis=1),
        sds=runs.std(axis=1, ddof=1),
        frames=int(options.get("frames", REDIGITIZED_FRAMES)),
        points=runs.shape[1],
    )
