"""Box's Complex method for bound- and inequality-constrained minimization.

A direct search (no derivatives) after M. J. Box (1965), "A new method of constrained
optimization and a comparison with other methods", Computer Journal 8:42-52, in the form of
J. A. Richardson and J. L. Kuester (1973), Algorithm 454 "The complex method for constrained
optimization", Comm. ACM 16(8):487-489: the method on which the thesis's COMPLEX/DCOM
subroutine was based (its own code is not available). The package is generic: it imports only
numpy and scipy's ``OptimizeResult``, and knows nothing of vaults (an import-linter contract).
:mod:`~vaultlib.complex.method` holds the search, :mod:`~vaultlib.complex.setup` the checked
problem, the initial complex and the progress lines.
"""

from vaultlib.complex.method import minimize_complex

__all__ = ["minimize_complex"]
