"""Figures, animations, the cut-off explorer and report tables: the book's views.

The only package that imports matplotlib, ipywidgets or myst-nb. :mod:`~vaultlib.views.plotting`
draws the stick figures, the horse and the book's figures; :mod:`~vaultlib.views.animation` the
offline vault animation; :mod:`~vaultlib.views.explore` the live and static cut-off explorers;
:mod:`~vaultlib.views.report` the comparison tables and glue helpers (:mod:`~vaultlib.views.headers`
their headers' words and units); :mod:`~vaultlib.views.decide`
the decisions a chapter puts into words, taken with a margin; :mod:`~vaultlib.views.optimum` the
optimum a build shows (its gymnast's). Every chapter uses them;
nothing below this package imports it.
"""
