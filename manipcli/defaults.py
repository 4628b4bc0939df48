"""The defaults and bounds that the command line's options show, known without numpy.

``manip --help`` and the help of every command print them, and the help imports neither
numpy nor the analysis; the modules that use them (:mod:`manipcli.analysis`,
:mod:`manipcli.golden`) import them from here, so each is defined once.
"""

from __future__ import annotations

import sys

from .registry import INDEX_NAMES as INDEX_NAMES  # the six indices, in order (data only: no numpy)

DEFAULT_TOL = 1e-9
"""Default relative tolerance of every rank decision."""
MIN_TOL = float(sys.float_info.epsilon)
"""The smallest tolerance: singular values are not known more closely than the machine precision
(``numpy.finfo(float).eps``, the same double)."""

DEFAULT_RTOL = 1e-7
"""Default relative tolerance of ``manip check``'s numeric comparison."""
DEFAULT_ATOL = 1e-10
"""Default absolute tolerance of ``manip check``'s numeric comparison."""
