"""Metrics of a detected edge map: pure functions of arrays, and a registry of them.

Every function takes the arrays it scores and returns plain Python floats (or a dict of
them); none reads files or knows a detector. Edge maps are 2-D, of one shape, bool or
numeric holding only 0 and 1; anything else raises ``ValueError`` naming the parameter.

Families (:data:`METRICS` lists every column with its direction and unit):

* pixel -- :func:`pixel_scores`: precision, recall, F1, IoU, accuracy, pixel-exact
  (the paper's Table 1).
* boundary -- :func:`boundary_scores`: precision, recall, F1 with a one-to-one maximum
  matching within ``max_dist`` (1 px, or the BSDS rule 0.0075 x diagonal).
* similarity -- :func:`cosine_similarity` and :func:`angle_degrees` of the contour matrix
  against the image, :func:`jaccard` against reference edges (Figures 10-11), and
  :func:`cosine_excess`, the cosine above :func:`chance_cosine`, the cosine of as many
  pixels placed at random (the cosine of a binary map grows with its density).
* distance -- :func:`pratt_fom`, and :func:`mean_distance` / :func:`hausdorff_distance`
  from detected pixels to the analytic contour.
* obstacle -- :func:`benchmarks.metrics.parts.obstacle_scores`: part recall (over all
  critical parts of a street obstacle, the horizontal ones and the vertical ones), whether
  the first step's nosing is found, and the false contour rate on the walkable ground;
  NaN for a scene without critical parts (the flat shapes), where they do not apply.

Apart from the obstacle family's "does not apply", empty inputs never give NaN. The one rule: agreement on "nothing" is perfect, and
nothing-versus-something is the worst value.

=================================  ==========  ===========  =============  =================
metric                             both empty  pred empty   truth empty    higher is better
=================================  ==========  ===========  =============  =================
precision, recall, f1, iou         1.0         0.0          0.0            yes
accuracy                           (TP+TN)/N, always defined               yes
tol_precision, tol_recall, tol_f1  1.0         0.0          0.0            yes
jaccard (pred vs reference)        1.0         0.0          0.0            yes
pratt_fom                          1.0         0.0          0.0            yes
cosine (contour map vs image)      1.0         0.0          0.0            yes
angle_deg                          0.0         90.0         90.0           no
cosine_excess                      0.0         0.0          0.0            yes
mean_dist, hausdorff               0.0 [1]_    diag [2]_    diag [1]_      no
=================================  ==========  ===========  =============  =================

"Empty" for cosine and angle means an all-zero matrix (an image that is all black).

.. [1] Only with a contour *map* (``geometry=None`` in :func:`score_all`); an analytic
   geometry is never empty.
.. [2] ``diag = hypot(H, W)``, the image diagonal: worse than any distance inside the image.

Precision with an empty prediction is 0.0 rather than the vacuous 1.0, so that a detector
that finds nothing never scores well; by symmetry recall with an empty truth is 0.0 too,
and swapping ``pred`` and ``gt`` always swaps precision and recall.
"""

from benchmarks.metrics.boundary import BSDS_FRACTION, boundary_scores, bsds_max_dist, match_edges
from benchmarks.metrics.distance import (
    GEOMETRY_KINDS,
    contour_distances,
    distance_scores,
    hausdorff_distance,
    mean_distance,
    pratt_fom,
)
from benchmarks.metrics.pixel import pixel_scores
from benchmarks.metrics.registry import FAMILIES, METRICS, Metric, get_metric, score_all
from benchmarks.metrics.similarity import (
    angle_degrees,
    angle_from_cosine,
    chance_cosine,
    cosine_excess,
    cosine_similarity,
    jaccard,
)

__all__ = [
    "BSDS_FRACTION",
    "FAMILIES",
    "GEOMETRY_KINDS",
    "METRICS",
    "Metric",
    "angle_degrees",
    "angle_from_cosine",
    "boundary_scores",
    "bsds_max_dist",
    "chance_cosine",
    "contour_distances",
    "cosine_excess",
    "cosine_similarity",
    "distance_scores",
    "get_metric",
    "hausdorff_distance",
    "jaccard",
    "match_edges",
    "mean_distance",
    "pixel_scores",
    "pratt_fom",
    "score_all",
]
