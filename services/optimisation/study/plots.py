"""A study's plots (``GET /v1/studies/{id}/plots/{name}``, ``demisurv study``), from its
summary rows (:mod:`.study_summary`), as PNG or SVG:

* ``min_pnp`` -- the front's minimum PNP against mission lifetime, one line per spacecraft
  class, a panel per value of the other axes (the paper's Fig. 19 style);
* ``lmf_gap`` -- the demisability gap (LMF range on the front) against the maximum tank count,
  one line per spacecraft class, a panel per value of the other axes (Fig. 20 style);
* ``composition`` -- each cell's front by material, shape and tank count (stacked shares); a
  spacecraft optimisation input's by each categorical or quantity variable (a panel per path).

A spacecraft optimisation input's study has the same measures (:mod:`.summary`: its front's
PNP and LMF ranges, objectives or not) and prefers the same fields at their paths in it
(``document.mission.lifetime_years``, ``document.spacecraft.mass_kg``). A study without those
axes plots against its own: the x axis is the preferred path when the study varies it, else
its first axis; the lines its next; the panels the rest. Non-numeric axis
values are placed in the order given; integer values (tank counts) are ticked as integers; a
measure equal in every cell (a gap of 1.0 everywhere) is said in words under the panels.
Matplotlib's object-oriented API only.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

from matplotlib.figure import Figure

from services.optimisation.plots import MATERIAL_COLOURS, TANK_COLOURS, padded_range, render
from services.optimisation.study.summary import count_groups

#: the preferred axes' paths in a tank scenario, and in a spacecraft optimisation input
LIFETIME, MASS, MAX_TANKS = ("mission.lifetime_years", "spacecraft.mass_kg",
                             "design_space.tanks.max")
SPACECRAFT_LIFETIME, SPACECRAFT_MASS = ("document.mission.lifetime_years",
                                        "document.spacecraft.mass_kg")
PLOTS = {
    "min_pnp": ("min_pnp", "minimum PNP on the front", (LIFETIME, SPACECRAFT_LIFETIME),
                (MASS, SPACECRAFT_MASS)),
    "lmf_gap": ("lmf_gap", "demisability gap (LMF range on the front)", (MAX_TANKS,),
                (MASS, SPACECRAFT_MASS)),
    "composition": None,
}
LABELS = {LIFETIME: "mission lifetime (years)", MASS: "spacecraft mass (kg)",
          MAX_TANKS: "maximum tank count", SPACECRAFT_LIFETIME: "mission lifetime (years)",
          SPACECRAFT_MASS: "spacecraft mass (kg)"}
#: a tank scenario's count groups, by title (a spacecraft input's are titled by their paths)
GROUP_TITLES = {"materials": "material", "shapes": "shape", "tanks": "tank count"}
SHAPE_COLOURS = {"sphere": "#8172b3", "cylinder": "#ccb974"}
_EXTRA = ["#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"]


def study_figure(name: str, rows: Sequence[Mapping], axes: Sequence[str],
                 fmt: str = "png") -> bytes:
    """PNG or SVG bytes of plot ``name`` (a key of :data:`PLOTS`) of the summary ``rows``."""
    if name not in PLOTS:
        raise ValueError(f"no study plot {name!r}; known: {', '.join(PLOTS)}")
    figure = (composition_figure(rows, axes) if name == "composition"
              else measure_figure(rows, axes, *PLOTS[name]))
    return render(figure, fmt)


def _label(path: str) -> str:
    return LABELS.get(path, path)


def _text(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value)


def _roles(axes: Sequence[str], x: Sequence[str], line: Sequence[str]
           ) -> tuple[str | None, str | None, list[str]]:
    """The x axis (the first of the preferred ``x`` the study varies, else its first axis),
    the lines' (likewise from ``line``) and the panels' (the rest)."""
    axes = list(axes)
    x_axis = next((a for a in x if a in axes), axes[0] if axes else None)
    rest = [a for a in axes if a != x_axis]
    line_axis = next((a for a in line if a in rest), rest[0] if rest else None)
    return x_axis, line_axis, [a for a in rest if a != line_axis]


def _positions(values: list) -> tuple[dict, list | None]:
    """x position of each axis value: itself when every value is a number, else its order."""
    unique = list(dict.fromkeys(_text(v) for v in values))
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return {_text(v): float(v) for v in values}, None
    return {u: float(i) for i, u in enumerate(unique)}, unique


def measure_figure(rows: Sequence[Mapping], axes: Sequence[str], measure: str, title: str,
                   x: Sequence[str], line: Sequence[str]) -> Figure:
    """``measure`` of each completed cell against the preferred axis ``x``, a line per value
    of the preferred ``line``, a panel per combination of the other axes (:func:`_roles`)."""
    x_axis, line_axis, panel_axes = _roles(axes, x, line)
    done = [r for r in rows if r.get(measure) is not None]
    panels: dict[tuple, list[Mapping]] = {}
    for r in done:
        panels.setdefault(tuple(_text(r["cell"].get(a)) for a in panel_axes), []).append(r)
    if not panels:
        panels[()] = []
    count = len(panels)
    columns = min(count, 3)
    lines_of = list(dict.fromkeys(_text(r["cell"].get(line_axis)) for r in done))
    colours = {v: TANK_COLOURS[i % len(TANK_COLOURS)] for i, v in enumerate(lines_of)}
    figure = Figure(figsize=(4.6 * columns + 0.8, 3.8 * math.ceil(count / columns)), dpi=110,
                    layout="constrained")
    grid = figure.subplots(math.ceil(count / columns), columns, squeeze=False, sharey=True)
    x_values = [r["cell"].get(x_axis) for r in done]
    positions, categories = _positions(x_values) if done else ({}, None)
    integers = (sorted({int(v) for v in positions.values()})
                if not categories and positions and all(float(v).is_integer()
                                                        for v in positions.values()) else None)
    measured = [float(r[measure]) for r in done]
    for ax, (key, members) in zip(grid.flat, panels.items()):
        for value in lines_of:
            points = sorted((positions[_text(r["cell"].get(x_axis))], r[measure])
                            for r in members if _text(r["cell"].get(line_axis)) == value)
            if points:
                ax.plot(*zip(*points), marker="o", color=colours[value],
                        label=f"{_label(line_axis)} = {value}" if line_axis else None)
        if categories:
            ax.set_xticks(range(len(categories)), categories, rotation=30, fontsize=8)
        elif integers:  # tank counts: 1, 2, 3, not 1.5
            ax.set_xticks(integers, [str(v) for v in integers])
        ax.set_title(", ".join(f"{_label(a)} = {v}" for a, v in zip(panel_axes, key))
                     or title, fontsize=9)
        ax.set_xlabel(_label(x_axis) if x_axis else "")
        ax.grid(True, color="0.92")
        if not members:
            ax.text(0.5, 0.5, "no completed cell", transform=ax.transAxes, ha="center",
                    va="center", color="0.4")
    for ax in list(grid.flat)[count:]:
        ax.set_visible(False)
    for ax in grid[:, 0]:
        ax.set_ylabel(title)
    if measured:  # a range around the values (sharey: one call sets every panel)
        grid.flat[0].set_ylim(*padded_range(measured))
    if measured and max(measured) - min(measured) < 1e-9:  # flat lines: say it in words
        figure.text(0.5, 0.01, f"every completed cell has {title} = {measured[0]:g}",
                    ha="center", va="bottom", fontsize=9, color="0.25")
    if line_axis and lines_of:
        grid.flat[0].legend(fontsize=8, framealpha=0.9)
    figure.suptitle(f"{title} against {_label(x_axis) if x_axis else 'cell'}")
    return figure


def _palette(group: str, keys: list[str]) -> dict[str, str]:
    if group == "materials" or group.endswith(".material"):
        return MATERIAL_COLOURS
    if group == "shapes" or group.endswith(".shape"):
        return SHAPE_COLOURS
    return {k: TANK_COLOURS[i % len(TANK_COLOURS)] for i, k in enumerate(keys)}


def composition_figure(rows: Sequence[Mapping], axes: Sequence[str]) -> Figure:
    """Each completed cell's front as shares of each count group (:func:`.summary
    .count_groups`: material, shape and tank count, or a spacecraft input's categorical and
    quantity variables), stacked bars, a bar per cell labelled by its axis values."""
    done = [r for r in rows if r.get("front_size")]
    labels = [", ".join(_text(r["cell"].get(a)) for a in axes) or str(r["index"]) for r in done]
    counts = [count_groups(r) for r in done]
    groups = list(dict.fromkeys(g for c in counts for g in c)) or [None]
    figure = Figure(figsize=(max(8.0, 0.26 * len(done) + 3), 3 * len(groups)), dpi=110,
                    layout="constrained")
    panels = figure.subplots(len(groups), 1, sharex=True, squeeze=False)[:, 0]
    for ax, group in zip(panels, groups):
        keys = list(dict.fromkeys(k for c in counts for k in c.get(group, ())))
        palette = _palette(group or "", keys)
        extra = iter(_EXTRA * 4)
        bottom = [0.0] * len(done)
        for key in keys:
            shares = [c.get(group, {}).get(key, 0) / r["front_size"] for r, c in zip(done, counts)]
            ax.bar(range(len(done)), shares, bottom=bottom, label=key,
                   color=palette.get(key) or next(extra), width=0.85)
            bottom = [b + s for b, s in zip(bottom, shares)]
        if group in GROUP_TITLES:
            ax.set_ylabel(f"share by {GROUP_TITLES[group]}")
        else:  # a variable's path is long: the panel's title
            ax.set_ylabel("share")
            ax.set_title(group or "", fontsize=9)
        ax.set_ylim(0, 1)
        if keys:
            ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    panels[-1].set_xticks(range(len(done)), labels, rotation=90, fontsize=7)
    panels[-1].set_xlabel(" / ".join(_label(a) for a in axes) or "cell")
    if not done:
        panels[0].text(0.5, 0.5, "no completed cell", transform=panels[0].transAxes,
                       ha="center", va="center", color="0.4")
    elif groups == [None]:
        panels[0].text(0.5, 0.5, "no categorical or quantity variable to count",
                       transform=panels[0].transAxes, ha="center", va="center", color="0.4")
    figure.suptitle("composition of each cell's front")
    return figure
