"""Designs of the tank problem and their genes (MODELS.md 6.2, 6.5).

Variables and genes (MODELS.md 6.2, 6.5): ``[material index, number of tanks, thickness_mm,
shape index]``; integer genes are real-coded with bounds widened by 0.5 on each side (the
optimiser widens :func:`variable_bounds`) and decoded by rounding half up, then clamped
(:func:`decode`). A :class:`Design` is canonical: thickness rounded to 1e-9 mm, so that equal
keys mean equal evaluations (bit-for-bit reproducibility whatever the cache hits).

Also :func:`design_space`, the exhaustive grid of MODELS.md 7, and :func:`parse_design` /
:func:`check_design` for a design given as JSON (``demisurv evaluate --design``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from models.materials import Material
from models.tanks import MAX_TANKS, SHAPES
from services.optimisation.scenario import Scenario, StrictModel
from services.platform.errors import InputError

#: Decoded thickness is rounded to this many decimals of a millimetre (1e-9 mm).
THICKNESS_DECIMALS = 9


def _design_key(material: str, shape: str, tanks: int, thickness_mm: float) -> str:
    """:meth:`Design.key` of canonical values (read back by :meth:`Design.from_key`)."""
    return f"{material}|{shape}|{tanks}|{thickness_mm:.{THICKNESS_DECIMALS}f}"


@dataclass(frozen=True)
class Design:
    """One tank design: all tanks share material, shape and wall thickness (MODELS.md 6.3).
    Canonical on construction: ``tanks`` an int, ``thickness_mm`` rounded to 1e-9 mm."""

    material: str
    tanks: int
    thickness_mm: float
    shape: str

    def __post_init__(self):
        if self.shape not in SHAPES:
            raise ValueError(f"shape must be one of {SHAPES}, not {self.shape!r}")
        tanks = int(self.tanks)
        if tanks != self.tanks or not 1 <= tanks <= MAX_TANKS:
            raise ValueError(f"tanks must be an integer in 1..{MAX_TANKS}")
        t = float(self.thickness_mm)
        if not (math.isfinite(t) and t > 0):
            raise ValueError("thickness_mm must be a positive number")
        object.__setattr__(self, "tanks", tanks)
        object.__setattr__(self, "thickness_mm", round(t, THICKNESS_DECIMALS) + 0.0)
        # formatted once: the orchestrator looks designs up by key several times per step
        object.__setattr__(self, "_key", _design_key(self.material, self.shape, tanks,
                                                     self.thickness_mm))

    @classmethod
    def _from_valid(cls, material: str, tanks: int, thickness_mm: float, shape: str) -> Design:
        """A design from values :func:`decode` has made valid (a known shape, an int tanks in
        range, a positive finite thickness): canonical as ``Design(...)``, without its checks,
        which cost the orchestrator half of its decoding time (80 designs per step)."""
        design = object.__new__(cls)
        thickness_mm = round(thickness_mm, THICKNESS_DECIMALS) + 0.0
        for name, value in (("material", material), ("tanks", tanks),
                            ("thickness_mm", thickness_mm), ("shape", shape),
                            ("_key", _design_key(material, shape, tanks, thickness_mm))):
            object.__setattr__(design, name, value)
        return design

    def key(self) -> str:
        return self._key

    @classmethod
    def from_key(cls, key: str) -> Design:
        """The design of a :meth:`key` (the thickness printed to the decimal it was rounded to
        reads back as the same float; a material name may itself hold ``|``)."""
        material, shape, tanks, thickness = key.rsplit("|", 3)
        return cls(material, int(tanks), float(thickness), shape)

    def to_dict(self) -> dict:
        # not dataclasses.asdict: it deep-copies, and the orchestrator calls this per design
        return {"material": self.material, "tanks": self.tanks,
                "thickness_mm": self.thickness_mm, "shape": self.shape}


class DesignIn(StrictModel):
    """A design as JSON (``demisurv evaluate --design``)."""

    material: str
    tanks: Annotated[int, Field(ge=1, le=MAX_TANKS)]
    thickness_mm: Annotated[float, Field(gt=0, le=100, allow_inf_nan=False)]
    shape: Literal["sphere", "cylinder"]


def parse_design(data: Mapping) -> Design:
    """Validate a design dict (pydantic ValidationError on a bad field)."""
    return Design(**DesignIn.model_validate(data).model_dump())


def check_design(design: Design, materials: Mapping[str, Material],
                 loc: tuple = ("design",)) -> None:
    """InputError naming ``design.material`` when the material is unknown. A design need not lie
    inside the scenario's design space to be evaluated."""
    if design.material not in materials:
        raise InputError(f"unknown material {design.material!r}", loc=loc + ("material",))


def variable_bounds(scenario: Scenario) -> tuple[list[float], list[float], list[bool]]:
    """(lower, upper, is_integer) of the variables [material index, tanks, thickness_mm, shape
    index]: integer variables by their first and last choice (the optimiser widens them by 0.5
    on each side to real-code them, MODELS.md 6.5)."""
    ds = scenario.design_space
    lower = [0.0, float(ds.tanks.min), float(ds.thickness_mm.min), 0.0]
    upper = [float(len(ds.materials) - 1), float(ds.tanks.max), float(ds.thickness_mm.max),
             float(len(ds.shapes) - 1)]
    return lower, upper, [True, True, False, True]


def decoder(scenario: Scenario) -> Callable[[Sequence[float]], Design]:
    """:func:`decode` for one scenario, its choices and bounds looked up once (the orchestrator
    decodes every generation's offspring)."""
    ds = scenario.design_space
    materials, shapes = tuple(ds.materials), tuple(ds.shapes)
    last_material, last_shape = len(materials) - 1, len(shapes) - 1
    tanks_min, tanks_max = ds.tanks.min, ds.tanks.max
    thickness_min, thickness_max = ds.thickness_mm.min, ds.thickness_mm.max
    floor, isfinite, make = math.floor, math.isfinite, Design._from_valid

    def decode_one(genes: Sequence[float]) -> Design:
        if len(genes) != 4:
            raise ValueError("a tank design has 4 genes: material, tanks, thickness_mm, shape")
        g0, g1, g2, g3 = float(genes[0]), float(genes[1]), float(genes[2]), float(genes[3])
        if not (isfinite(g0) and isfinite(g1) and isfinite(g2) and isfinite(g3)):
            raise ValueError(f"genes must be finite: {list(genes)}")
        # integer genes round half up (deterministic, symmetric), then clamp to their choices
        return make(materials[min(max(floor(g0 + 0.5), 0), last_material)],
                    min(max(floor(g1 + 0.5), tanks_min), tanks_max),
                    min(max(g2, thickness_min), thickness_max),
                    shapes[min(max(floor(g3 + 0.5), 0), last_shape)])

    return decode_one


def decode(scenario: Scenario, genes: Sequence[float]) -> Design:
    """The design of a gene vector: integer genes rounded (half up) and clamped to their
    choices, thickness clamped to its bounds (and rounded to 1e-9 mm by :class:`Design`)."""
    return decoder(scenario)(genes)


def encode(scenario: Scenario, design: Design) -> list[float]:
    """Genes decoding to ``design`` (the design must be in the design space)."""
    ds = scenario.design_space
    return [float(ds.materials.index(design.material)), float(design.tanks),
            float(design.thickness_mm), float(ds.shapes.index(design.shape))]


def design_space(scenario: Scenario, thickness_points: int) -> list[Design]:
    """Every material x shape x tank count, thickness on a uniform grid of ``thickness_points``
    from min to max inclusive (the exhaustive sweep of MODELS.md 7), in that nesting order."""
    if thickness_points < 2:
        raise ValueError("thickness_points must be at least 2")
    ds = scenario.design_space
    grid = np.linspace(ds.thickness_mm.min, ds.thickness_mm.max, thickness_points)
    return [Design(m, n, float(t), s) for m in ds.materials for s in ds.shapes
            for n in range(ds.tanks.min, ds.tanks.max + 1) for t in grid]
