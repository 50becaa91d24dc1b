"""A scene as files (image, mask and contour PNGs plus a JSON sidecar) and back.

:func:`scene_files` returns the bytes of each file, so that the caller writes them
(atomically, in ``benchmarks``); :func:`read_scene` loads a written scene.
"""

from __future__ import annotations

import dataclasses
import json
import types
from pathlib import Path

import cv2
import numpy as np

from .degrade import apply_degradations, check_steps
from .scene import Scene
from .street import StreetScene

__all__ = ["FORMAT", "FORMAT_VERSION", "degrade_scene", "read_scene", "scene_files"]

FORMAT = "csm-bench-scene"
FORMAT_VERSION = 1
_SUFFIXES = {"image": ".png", "contour": "_contour.png", "mask": "_mask.png"}
_STREET_SUFFIXES = {"ground": "_ground.png"}


def degrade_scene(scene: Scene, steps, *, seed=0) -> Scene:
    """The scene with its image degraded by :func:`synthetic.apply_degradations`.

    Ground truth, geometry and params are unchanged; the steps (as
    :func:`synthetic.check_steps` returns them: a triple with its options, defaults filled
    in, for a kind that takes options, else a pair; float levels) and seed are recorded in
    ``degradations`` and ``degradation_seed``. A scene is degraded once, from clean.
    """
    _check_scene(scene)
    if scene.degradations:
        raise ValueError(
            f"Invalid scene. Should be clean (not yet degraded). Got: {scene.degradations!r}"
        )
    steps = tuple(check_steps(steps))  # an iterator is read once, here
    image = apply_degradations(scene.image, steps, seed=seed)
    # replace() keeps the scene's class (a street scene keeps its parts and ground).
    return dataclasses.replace(scene, image=image, degradations=steps, degradation_seed=int(seed))


def _check_scene(scene) -> None:
    if not isinstance(scene, Scene):
        raise ValueError(f"Invalid scene. Should be a synthetic.Scene. Got: {type(scene).__name__}")


def _png(array: np.ndarray) -> bytes:
    ok, buffer = cv2.imencode(".png", array)
    if not ok:  # pragma: no cover - OpenCV always encodes uint8 gray images
        raise RuntimeError("OpenCV failed to encode PNG")
    return buffer.tobytes()


def scene_files(scene: Scene, stem: str) -> dict[str, bytes]:
    """The files of a scene as ``{file name: bytes}``.

    Parameters
    ----------
    scene : Scene
    stem : str
        Base file name without directory: gives ``<stem>.png`` (image),
        ``<stem>_contour.png`` and ``<stem>_mask.png`` (0/255) and ``<stem>.json``.

    Returns
    -------
    dict of str to bytes

    Notes
    -----
    The sidecar holds ``format``, ``version``, ``shape``, ``size`` ([H, W]), ``seed``,
    ``params``, ``degradations`` (list of ``{"kind", "level"}``, with ``"options"`` for a
    kind that takes options), ``degradation_seed``,
    ``geometry`` and ``files`` (the role of each file name). A street scene
    (:class:`synthetic.street.StreetScene`) also writes ``<stem>_ground.png``, and its
    sidecar lists each critical part's pixels, nearest part first, as ``parts``:
    ``[[name, [[row, col], ...]], ...]``.

    Examples
    --------
    >>> from synthetic import make_scene
    >>> sorted(scene_files(make_scene("circle", size=(16, 16)), "c0"))
    ['c0.json', 'c0.png', 'c0_contour.png', 'c0_mask.png']
    """
    _check_scene(scene)
    if not isinstance(stem, str) or not stem or "/" in stem or "\\" in stem or stem in {".", ".."}:
        raise ValueError(f"Invalid stem. Should be a file name without directory. Got: {stem!r}")
    street = isinstance(scene, StreetScene)
    suffixes = {**_SUFFIXES, **(_STREET_SUFFIXES if street else {})}
    names = {role: stem + suffix for role, suffix in suffixes.items()}
    sidecar = {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "shape": scene.shape,
        "size": list(scene.size),
        "seed": scene.params.get("seed"),
        "params": scene.params,
        "degradations": [_step_record(*step) for step in scene.degradations],
        "degradation_seed": scene.degradation_seed,
        "geometry": scene.geometry,
        "files": names,
    }
    files = {
        names["image"]: _png(scene.image),
        names["contour"]: _png(scene.contour.astype(np.uint8) * 255),
        names["mask"]: _png(scene.mask.astype(np.uint8) * 255),
    }
    if street:
        # A list of pairs, not an object: the sidecar's keys are sorted, the parts' order
        # (nearest first) is kept.
        sidecar["parts"] = [[k, np.argwhere(v).tolist()] for k, v in scene.parts.items()]
        files[names["ground"]] = _png(scene.ground.astype(np.uint8) * 255)
    text = json.dumps(sidecar, indent=2, sort_keys=True, allow_nan=False) + "\n"
    return {**files, f"{stem}.json": text.encode("utf-8")}


def _step_record(kind, level, *options) -> dict:
    # A kind with options records them (defaults filled in); a pair stays without.
    return {"kind": kind, "level": level, **({"options": options[0]} if options else {})}


def _recorded(records) -> list:
    # The recorded steps as given steps: (kind, level) or (kind, level, options).
    return [
        (r["kind"], r["level"], *(() if r.get("options") is None else (r["options"],)))
        for r in records
    ]


def _steps(steps: list, sidecar_path: Path) -> tuple:
    # The recorded steps checked as check_steps checks given ones (a bool, an unknown kind
    # or option, a value out of range is refused), as degrade_scene records them.
    try:
        checked = check_steps(steps)
    except ValueError as exc:
        raise ValueError(
            f"Invalid scene sidecar {str(sidecar_path)!r}: malformed 'degradations' "
            f"{steps!r}. {exc}"
        ) from None
    return tuple(checked)


def _sidecar_path(path_or_stem) -> Path:
    path = Path(path_or_stem)
    name = path.name
    suffixes = (*_SUFFIXES.values(), *_STREET_SUFFIXES.values())
    for suffix in (".json", *sorted(suffixes, key=len, reverse=True)):
        if name.endswith(suffix):
            name = name[: -len(suffix)]
            break
    return path.with_name(name + ".json")


def _tuples(points):
    return [tuple(float(c) for c in p) for p in points]


def _geometry(geometry: dict | None) -> dict | None:
    # JSON has no tuples: give points back the (x, y) tuples make_scene builds.
    if geometry is None:  # a street scene
        return None
    geometry = dict(geometry)
    if "vertices" in geometry:
        geometry["vertices"] = _tuples(geometry["vertices"])
    if "center" in geometry:
        geometry["center"] = tuple(float(c) for c in geometry["center"])
    if "polygons" in geometry:
        geometry["polygons"] = [_tuples(q) for q in geometry["polygons"]]
    return geometry


def _read_png(path: Path, size, *, binary: bool) -> np.ndarray:
    data = np.frombuffer(path.read_bytes(), dtype=np.uint8)
    array = cv2.imdecode(data, cv2.IMREAD_UNCHANGED)
    if array is None or array.dtype != np.uint8 or array.shape != tuple(size):
        got = "undecodable" if array is None else f"dtype {array.dtype}, shape {array.shape}"
        raise ValueError(
            f"Invalid scene file {str(path)!r}. Should be a {size[0]}x{size[1]} 8-bit "
            f"gray PNG. Got: {got}"
        )
    if binary:
        if not np.isin(array, (0, 255)).all():
            raise ValueError(f"Invalid scene file {str(path)!r}. Should hold only 0 and 255.")
        return array == 255
    return array


def read_scene(path_or_stem) -> Scene:
    """Load a scene written from :func:`scene_files`.

    Parameters
    ----------
    path_or_stem : str or os.PathLike
        ``DIR/<stem>``, or the path of any of its files (``.json``, ``.png``,
        ``_mask.png``, ``_contour.png``).

    Returns
    -------
    Scene
        Equal to the written one: same arrays, params, geometry and degradations.

    Raises
    ------
    OSError
        A file is missing.
    ValueError
        A file is not what the sidecar describes.
    """
    sidecar_path = _sidecar_path(path_or_stem)
    try:
        meta = json.loads(sidecar_path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"Invalid scene sidecar {str(sidecar_path)!r}: {exc}") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise ValueError(
            f"Invalid scene sidecar {str(sidecar_path)!r}. Should have format {FORMAT!r}."
        )
    if meta.get("version") != FORMAT_VERSION:
        raise ValueError(
            f"Unsupported scene format version in {str(sidecar_path)!r}. "
            f"Should be {FORMAT_VERSION}. Got: {meta.get('version')!r}"
        )
    try:
        folder, names, size = sidecar_path.parent, meta["files"], tuple(meta["size"])
        paths = {role: folder / names[role] for role in _SUFFIXES}
        fields = {
            "shape": meta["shape"],
            "geometry": _geometry(meta["geometry"]),
            "params": meta["params"],
            "degradations": _recorded(meta["degradations"]),
            "degradation_seed": meta["degradation_seed"],
        }
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(
            f"Invalid scene sidecar {str(sidecar_path)!r}: a field is missing or malformed "
            f"({exc!r})."
        ) from None
    fields["degradations"] = _steps(fields["degradations"], sidecar_path)
    arrays = {
        "image": _read_png(paths["image"], size, binary=False),
        "mask": _read_png(paths["mask"], size, binary=True),
        "contour": _read_png(paths["contour"], size, binary=True),
    }
    if "parts" not in meta:
        return Scene(**arrays, **fields)
    try:
        ground = _read_png(folder / names["ground"], size, binary=True)
        parts = {}
        for name, pixels in meta["parts"]:
            part = np.zeros(size, bool)
            rows, cols = np.asarray(pixels, dtype=np.int64).reshape(-1, 2).T
            part[rows, cols] = True
            parts[name] = part
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise ValueError(
            f"Invalid scene sidecar {str(sidecar_path)!r}: malformed parts ({exc!r})."
        ) from None
    return StreetScene(**arrays, **fields, parts=types.MappingProxyType(parts), ground=ground)
