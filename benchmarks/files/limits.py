"""The resource limits of the command line, in one place.

Past each of them a command would run out of memory (a MemoryError or an OpenCV
out-of-memory traceback, or the kernel killing it) or time partway through, so the
input is refused up front with a message naming the limit, or, for the learned models
of ``csm-bench detect``, scaled down with a warning.
"""

from __future__ import annotations

__all__ = [
    "MAX_BSDS_MAX_DIST",
    "MAX_FRAME_SIDE",
    "MAX_IMAGE_PIXELS",
    "MAX_MODEL_PIXELS",
    "MAX_THRESHOLDS",
    "MAX_WORKERS_PER_CORE",
]

#: Pixels of an image read from disk, checked from its header before it is decoded:
#: 8192 x 8192, as synthetic scenes (``synthetic.scene.MAX_PIXELS``, not imported: the
#: command line's help reads this module). ``csm-bench detect`` on an 8192 x 8192 grey
#: PNG then peaks at 1.5 GB of memory with csm (14 s) and 4.0 GB with canny (46 s).
MAX_IMAGE_PIXELS = 2**26

#: Longest side of the frames of ``csm-bench stream --size``.
MAX_FRAME_SIDE = 8192

#: Pixels a learned model (``hed``, ``hed-int8``, ``onnx``) runs on: 2**21, so a
#: 1920 x 1080 frame fits. HED then peaks at 1.5 GB of memory (at 1672 x 1254; 2.7 GB at
#: 2048 x 2048, and over 7.9 GB at 4000 x 3000). ``csm-bench detect --method hed``
#: on a 4000 x 3000 photo, scaled to 1672 x 1254, peaks at 2.3 GB and takes about a minute.
MAX_MODEL_PIXELS = 2**21

#: Thresholds of ``csm-bench eval-bsds`` (the standard protocol uses 99). The counts
#: are stored per threshold and image: a million took over 60 s and a 69 MB cache entry
#: for one small image.
MAX_THRESHOLDS = 1000

#: ``csm-bench eval-bsds --max-dist`` (the standard is 0.0075 of the diagonal). The
#: candidate pairs grow with the square of the radius: on one 321 x 481 image with 5
#: annotators, 0.05 peaks at 0.7 GB and 0.1 at 1.5 GB; 1000 asked numpy for 244 GiB.
MAX_BSDS_MAX_DIST = 0.05

#: Worker processes of the local pool and of a dask ``LocalCluster``, per core. Each
#: holds its own detectors and frames (about 250 MiB with HED) and the pool starts one
#: per pending task: ``--workers 100000`` would fork until memory ran out.
MAX_WORKERS_PER_CORE = 4
