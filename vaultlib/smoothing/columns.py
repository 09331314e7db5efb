"""The cut-off selectors on every column of a record at once (chapter 3's selector study).

:func:`select_cutoffs` gives, for a record of k columns, the cut-off each selector of
:mod:`vaultlib.smoothing.cutoff` chooses for each column: the same numbers as
:func:`~vaultlib.smoothing.cutoff.select_cutoff` on one column after another, with the filter
run once per cut-off over all k columns and the residuals shared by the selectors that search
the same grid (sign changes, whiteness, residual analysis).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

import vaultlib.smoothing.cutoff as _cutoff
from vaultlib.smoothing.filters import _as_signal
from vaultlib.smoothing.gcv import gcv_spline


def select_cutoffs(
    x, /, fs: float, methods: Iterable[str] = _cutoff.METHODS, *, cutoffs=None
) -> dict[str, np.ndarray]:
    """Each selector's cut-off (Hz) for every column of ``x``, NaN where it finds none.

    Parameters
    ----------
    x : array_like, shape (n, k)
        Raw records (any unit), time along axis 0, n >= 10, finite.
    fs : float
        Sampling rate (Hz).
    methods : iterable of str
        Selectors of :data:`vaultlib.smoothing.cutoff.METHODS`.
    cutoffs : array_like, shape (m,), optional, keyword-only
        Cut-offs (Hz) searched by the grid-based selectors
        (:data:`vaultlib.smoothing.cutoff.GRID_METHODS`); ignored by the others. Default:
        :func:`vaultlib.smoothing.cutoff.default_cutoffs`.

    Returns
    -------
    dict of str to ndarray, shape (k,)
        Per method, in the order given: ``select_cutoff(x[:, j], fs, method, cutoffs=...)``
        for every column j (the thesis's filter, each selector's other defaults), NaN where
        that raises ValueError (its criterion is never met, e.g. no sign-change count reaches
        (n - 1)/2 on the grid). Not limited to fs/2: the spectrum and GCV cut-offs may exceed
        it.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(300) / 100.0
    >>> x = np.column_stack([np.sin(2 * np.pi * 2.0 * t), np.cos(2 * np.pi * 3.0 * t)])
    >>> select_cutoffs(x, 100.0, ["spectrum"])["spectrum"].tolist()
    [2.0, 3.0]
    """
    methods = tuple(methods)
    for m in methods:
        if m not in _cutoff.METHODS:
            raise ValueError(f"methods must be among {_cutoff.METHODS}, got {m!r}")
    a = _as_signal(x, min_samples=10)
    if a.ndim != 2:
        raise ValueError(f"x must have shape (n, k), got {a.shape}")
    _, fs, fc = _cutoff._prepare(a[:, 0], fs, cutoffs)  # the checks of fs and the grid
    shared: dict[str, np.ndarray] = {}  # residuals (k, m, n), computed when first needed

    def residuals(name: str, grid) -> np.ndarray:
        if name not in shared:
            shared[name] = _cutoff._residuals(a, fs, grid, 2, False)
        return shared[name]

    fit = _cutoff._fit_grid(fs, None)
    time = np.arange(len(a)) / fs
    choose = {
        "sign_changes": lambda j: _cutoff._sign_change_selection(
            len(a), fc, residuals("grid", fc)[j]
        ),
        "residual": lambda j: _cutoff._residual_selection(
            fc, residuals("grid", fc)[j], fit, residuals("fit", fit)[j]
        ),
        "spectrum": lambda j: _cutoff.power_spectrum_cutoff(a[:, j], fs),
        "gcv": lambda j: gcv_spline(a[:, j], time),
        "whiteness": lambda j: _cutoff._whiteness_selection(
            fc, residuals("grid", fc)[j], rule="closest", max_lag=None, alpha=0.05
        ),
    }
    out = {}
    for m in methods:
        values = []
        for j in range(a.shape[1]):
            try:
                values.append(float(choose[m](j).cutoff))
            except ValueError:  # the selector's criterion is never met on its grid
                values.append(np.nan)
        out[m] = np.array(values)
    return out
