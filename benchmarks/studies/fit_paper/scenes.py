"""The scenes of the fit: each shape rendered once, noised, and scored pixel for pixel.

A scene and its noise are pure functions of (shape, size, noise sigma, seed), whichever
process builds them, so the fit is the same for any worker count.
"""

from __future__ import annotations

import zlib

import numpy as np

__all__ = ["NOISE", "pixel_pr", "render_scene"]

#: The degradation of :mod:`synthetic` that the grid's noise sigmas are levels of.
NOISE = "gaussian_noise"


def _noise_seed(seed: int, size: int, sigma: float, shape: str) -> int:
    """The noise's seed: a function of the scene and the level only, whoever computes it."""
    words = [seed, size, int(round(sigma * 1000)), zlib.crc32(shape.encode())]
    return int(np.random.SeedSequence(words).generate_state(1)[0])


def render_scene(shape: str, size: int, sigma: float, seed: int, contours) -> tuple:
    """The (noisy) image of one scene and its truth under each contour definition.

    One render serves every definition: the three shapes are one region each, so the
    mask is their label map (:func:`synthetic.raster.contour_map`).
    """
    import synthetic
    from synthetic.raster import contour_map

    scene = synthetic.make_scene(shape, size=(size, size), seed=seed)
    labels = scene.mask.astype(np.int32)
    truths = {c: contour_map(labels, c) for c in contours}
    image = scene.image
    if sigma > 0:
        image = synthetic.degrade(image, NOISE, sigma, seed=_noise_seed(seed, size, sigma, shape))
    return image, truths


def pixel_pr(pred, truth) -> list[float]:
    """``[precision, recall]`` of a binary edge map against a truth, pixel for pixel."""
    from benchmarks.metrics import pixel_scores

    scores = pixel_scores(pred, truth)
    return [scores["precision"], scores["recall"]]
