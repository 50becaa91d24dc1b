"""The combined submatrix method (CSM) of contour detection and its optimiser.

Poliarus & Poliakov (2026), *Smart Wearable Technology*. This package knows nothing of
how it is evaluated: it imports no other package of csm-bench. Its modules, one job each:

The method (section 4 of the paper)

- :mod:`csm.image`: input checks and conversion to gray levels;
- :mod:`csm.configs`: a configuration (:class:`Config`), the checks of its values, and
  :func:`load_configs`, the one parser of the settings file the optimiser writes;
- :mod:`csm.sums`: tile sums of squared pixel differences (the numpy reference);
- :mod:`csm.lines`: per-tile line decisions drawn into a contour map;
- :mod:`csm.differences`: :class:`PairDifferences`, the numpy reference built from those;
- :mod:`csm.backends`: which implementation computes a call (:data:`BACKENDS`);
- :mod:`csm.submatrix`: the public functions, :func:`submatrix_strength`,
  :func:`submatrix_edges`, :func:`combined_strength`, :func:`combined_edges`;
- ``csm._kernel``, ``csm._rowpass``, ``csm._jit``: the compiled kernel (numba, private),
  equal to the reference bit for bit.

The optimiser (section 5)

- :mod:`csm.options`: the options of :func:`optimize` and their checks;
- :mod:`csm.genes`: the gene vector's layout, decoding and genetic operators;
- :mod:`csm.fitness`: the fitness of configurations on one image, and Canny's reference;
- :mod:`csm.evaluator`: memoised, optionally parallel evaluation of candidate batches;
- :mod:`csm.optimizers`: one module per optimiser (``ga``, ``random_search``, ``de``);
- :mod:`csm.result`: :class:`OptimizeResult` and :func:`convergence_records`;
- :mod:`csm.optimize`: :func:`optimize`, which checks, builds and dispatches.
"""

from .backends import BACKENDS
from .configs import THRESHOLD_MODES, Config, load_configs
from .differences import PairDifferences
from .image import as_gray, as_rgb, check_image
from .optimize import optimize
from .result import OptimizeResult, convergence_records
from .submatrix import combined_edges, combined_strength, submatrix_edges, submatrix_strength

__all__ = [
    "BACKENDS",
    "THRESHOLD_MODES",
    "Config",
    "OptimizeResult",
    "PairDifferences",
    "as_gray",
    "as_rgb",
    "check_image",
    "combined_edges",
    "combined_strength",
    "convergence_records",
    "load_configs",
    "optimize",
    "submatrix_edges",
    "submatrix_strength",
]
