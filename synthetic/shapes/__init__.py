"""The flat scene generators: parameters, their defaults and the regions they paint.

Every generator draws the same uniform numbers from the scene's generator in the
same order whether or not a parameter is given, so giving one parameter (say
``rotation``) leaves every other drawn value unchanged: an orientation sweep is
``make_scene("rectangle", rotation=angle)`` over angles with a fixed seed.

Drawn shapes fit inside the image with a margin of one pixel: every vertex (or the
whole circle) lies in ``[1, W - 2] x [1, H - 2]``. Given sizes are used as given; when
they leave no room, a drawn centre falls back to the image centre. A given centre must
lie in the image, and a scene whose shape shows no edge (it covers no pixel centre, or
the whole image) is refused, so that no scene has an empty contour.

One job per module:

- :mod:`~synthetic.shapes.specs`: the drawn ranges, default gray levels and fixed values;
- :mod:`~synthetic.shapes.bounds`: each parameter's declared range (:data:`BOUNDS`) and
  the gray levels that must differ;
- :mod:`~synthetic.shapes.geometry`: rotations, boxes and placement in the image;
- :mod:`~synthetic.shapes.builders`: one builder per shape;
- :mod:`~synthetic.shapes.registry`: :data:`SHAPES` by name, :func:`build_shape` and
  :func:`check_shape_params`.
"""

from .bounds import BOUNDS, Bound
from .registry import SHAPES, ShapeSpec, build_shape, check_shape_params

__all__ = ["BOUNDS", "SHAPES", "Bound", "ShapeSpec", "build_shape", "check_shape_params"]
