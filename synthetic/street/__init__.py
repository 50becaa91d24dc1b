"""Urban obstacles in perspective, with exact ground truth and labelled critical parts.

:func:`make_street` renders an obstacle of :data:`synthetic.obstacles.OBSTACLES` (stairs
up and down, a curb, a pole, a bollard, a door, a pillar) through a chest-height
:class:`~synthetic.pinhole.Camera`. Each pixel shows the surface its centre's ray meets
first (:func:`synthetic.raycast.cast`), and the ground truth (:func:`street_contour`)
marks the boundaries between the surfaces the pixel centres show.

One job per module:

- :mod:`~synthetic.street.lighting`: the image, in linear light from the sun and the sky
  with shadows, supersampled and gamma-encoded;
- :mod:`~synthetic.street.contour`: the contour across surface boundaries, and the
  critical parts' pixels (3-D polylines of the obstacle, each contour pixel within
  :data:`PART_TOLERANCE` of a part's image given to the nearest part only);
- :mod:`~synthetic.street.checks`: the obstacle's parameters and the options
  (:func:`check_street_params`);
- :mod:`~synthetic.street.make`: :func:`make_street` and :class:`StreetScene`.
"""

from .checks import CAMERA_FIELDS, MAX_SKEW, check_street_params
from .contour import PART_TOLERANCE, street_contour
from .lighting import AMBIENT, ANTIALIAS, DIRECT, SKY, WHITE
from .make import StreetScene, make_street

__all__ = [
    "AMBIENT",
    "ANTIALIAS",
    "CAMERA_FIELDS",
    "DIRECT",
    "MAX_SKEW",
    "PART_TOLERANCE",
    "SKY",
    "WHITE",
    "StreetScene",
    "check_street_params",
    "make_street",
    "street_contour",
]
