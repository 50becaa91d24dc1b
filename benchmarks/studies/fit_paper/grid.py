"""The fit-paper grid: a TOML file, read and checked into a :class:`Grid`.

Shipped as ``benchmarks/grids/paper.toml`` (the default) and ``small.toml``::

    contours = ["inner4", "perim8", "outer", "band2"]   # synthetic.CONTOURS
    sizes = [256, 512, 1024]          # square images, side in pixels
    noise_sigmas = [0, 5, 10]         # Gaussian noise sigma, gray levels, in [0, 255]
    sobel_thinning = [true, false]
    seeds = [0, 1, 2]                 # scene seeds; the mean over them is compared
    tolerance = 0.01                  # in (0, 1): |ours - paper| <= tolerance is reproduced
    relative_tolerance = 0.25         # in (0, 1]: the strict count, also <= 0.25 x paper
    [csm]
    budget = 300                      # settings evaluated by the seeded random search
    configs = 2                       # (m, n, threshold) configurations per setting
    seed = 0
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

import numpy as np

from bench_common.checks import check_number
from bench_common.naming import unknown_name_error

from .scenes import NOISE

__all__ = ["Grid", "grid_names", "load_grid"]

_TOP_KEYS = {
    "contours",
    "sizes",
    "noise_sigmas",
    "sobel_thinning",
    "seeds",
    "tolerance",
    "relative_tolerance",
    "csm",
}
_CSM_KEYS = {"budget", "configs", "seed"}
#: Largest image side of a grid: a 4096 x 4096 scene already takes seconds per detector.
MAX_SIDE = 4096
MAX_BUDGET = 100_000
#: Largest noise sigma of a grid, in gray levels: the whole range of an 8-bit image.
MAX_NOISE_SIGMA = 255


@dataclass(frozen=True)
class Grid:
    """A validated fit-paper grid (see the module docstring for the keys)."""

    contours: tuple[str, ...]
    sizes: tuple[int, ...]
    noise_sigmas: tuple[float, ...]
    sobel_thinning: tuple[bool, ...]
    seeds: tuple[int, ...]
    tolerance: float
    relative_tolerance: float
    csm_budget: int
    csm_configs: int
    csm_seed: int
    source: str

    def conditions(self) -> list[dict]:
        """Every condition, in grid order."""
        return [
            {"contour": c, "size": s, "noise_sigma": n, "sobel_thinning": t}
            for c in self.contours
            for s in self.sizes
            for n in self.noise_sigmas
            for t in self.sobel_thinning
        ]

    def to_dict(self) -> dict:
        return {
            "contours": list(self.contours),
            "sizes": list(self.sizes),
            "noise_sigmas": list(self.noise_sigmas),
            "sobel_thinning": list(self.sobel_thinning),
            "seeds": list(self.seeds),
            "tolerance": self.tolerance,
            "relative_tolerance": self.relative_tolerance,
            "csm": {"budget": self.csm_budget, "configs": self.csm_configs, "seed": self.csm_seed},
            "source": self.source,
        }


def grid_names() -> list[str]:
    """Names of the grids shipped with the package."""
    folder = resources.files("benchmarks") / "grids"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def _fail(source: str, message: str) -> ValueError:
    return ValueError(f"Invalid grid {source}: {message}")


def _list(data: dict, key: str, source: str, check) -> tuple:
    values = data.get(key)
    if not isinstance(values, list) or not values:
        raise _fail(source, f"{key!r} should be a non-empty list. Got: {values!r}")
    out = tuple(check(v) for v in values)
    if len(set(out)) != len(out):
        raise _fail(source, f"{key!r} has repeated values. Got: {values!r}")
    return out


def _int(value, key: str, source: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise _fail(source, f"{key!r} should hold integers in [{low}, {high}]. Got: {value!r}")
    return value


def _fraction(value, key: str, source: str, *, closed: bool) -> float:
    """A number in (0, 1), or (0, 1] with ``closed``."""
    try:
        number = float(check_number(value, name=key, positive=True))
    except ValueError:
        number = 0.0
    if not 0 < number < 1 and not (closed and number == 1):
        interval = "(0, 1]" if closed else "(0, 1)"
        raise _fail(source, f"{key!r} should be a number in {interval}. Got: {value!r}")
    return number


def _read(grid) -> tuple[str, str]:
    """``(source, text)`` of a grid. A shipped name is the shipped grid, whatever the
    working directory holds; the argument is a file when it has a path separator or
    ends in ``.toml``, or when it names no shipped grid and a file has that name."""
    grid = str(grid)
    names = grid_names()
    is_path = grid.endswith(".toml") or any(sep and sep in grid for sep in (os.sep, os.altsep))
    if is_path or (grid not in names and Path(grid).exists()):
        path = Path(grid)
        if path.is_dir():
            raise ValueError(f"Invalid grid: a directory, not a TOML file. Got: {grid!r}")
        if not path.is_file():
            raise ValueError(f"Invalid grid: no such file {grid!r}")
        try:
            return str(path), path.read_text(encoding="utf-8")
        except UnicodeDecodeError as exc:
            raise _fail(str(path), f"not UTF-8 text: {exc.reason} at byte {exc.start}") from None
    if grid not in names:
        raise unknown_name_error("grid", grid, names)
    text = (resources.files("benchmarks") / "grids" / f"{grid}.toml").read_text("utf-8")
    return f"'{grid}' (shipped)", text


def _check_keys(table: dict, allowed: set, where: str, source: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise _fail(
            source,
            f"unknown key {unknown[0]!r} in {where} (value {table[unknown[0]]!r}). "
            f"Allowed keys: {', '.join(sorted(allowed))}",
        )


def load_grid(grid="paper") -> Grid:
    """Load and validate a grid by shipped name (``paper``, ``small``) or TOML path.

    Raises
    ------
    ValueError
        For an unknown name, an unreadable or malformed file, or an unknown or invalid
        key, naming the key, the value and the file.
    """
    import synthetic

    source, text = _read(grid)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _fail(source, f"not valid TOML: {exc}") from None
    _check_keys(data, _TOP_KEYS, "the top level", source)

    def contour(value):
        if not isinstance(value, str) or value not in synthetic.CONTOURS:
            error = unknown_name_error("contour", value, synthetic.CONTOURS)
            raise _fail(source, f"'contours': {error}")
        return value

    def sigma(value):
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not 0 <= value <= MAX_NOISE_SIGMA
        ):
            raise _fail(
                source,
                f"'noise_sigmas' should hold numbers in [0, {MAX_NOISE_SIGMA}] (gray levels). "
                f"Got: {value!r}",
            )
        try:
            synthetic.degrade(np.zeros((8, 8), np.uint8), NOISE, value)
        except ValueError as exc:
            raise _fail(source, f"'noise_sigmas': {exc}") from None
        return float(value)

    def flag(value):
        if not isinstance(value, bool):
            raise _fail(source, f"'sobel_thinning' should hold true or false. Got: {value!r}")
        return value

    # An absolute tolerance of 1 or more reproduces every precision and recall.
    tolerance = _fraction(data.get("tolerance", 0.01), "tolerance", source, closed=False)
    relative = _fraction(
        data.get("relative_tolerance", 0.25), "relative_tolerance", source, closed=True
    )
    csm_table = data.get("csm", {})
    if not isinstance(csm_table, dict):
        raise _fail(source, f"'csm' should be a table. Got: {csm_table!r}")
    _check_keys(csm_table, _CSM_KEYS, "[csm]", source)
    return Grid(
        contours=_list(data, "contours", source, contour),
        sizes=_list(data, "sizes", source, lambda v: _int(v, "sizes", source, 8, MAX_SIDE)),
        noise_sigmas=_list(data, "noise_sigmas", source, sigma),
        sobel_thinning=_list(data, "sobel_thinning", source, flag),
        seeds=_list(data, "seeds", source, lambda v: _int(v, "seeds", source, 0, 2**32 - 1)),
        tolerance=tolerance,
        relative_tolerance=relative,
        csm_budget=_int(csm_table.get("budget", 300), "csm.budget", source, 1, MAX_BUDGET),
        csm_configs=_int(csm_table.get("configs", 2), "csm.configs", source, 1, 8),
        csm_seed=_int(csm_table.get("seed", 0), "csm.seed", source, 0, 2**32 - 1),
        source=source,
    )
