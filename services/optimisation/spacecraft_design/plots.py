"""Plots of a spacecraft optimisation's front:

* :func:`front_figure` (``front.png``): every evaluated feasible design in grey and the front
  in colour, on the first two objectives' scores (a third objective colours the front);
* :func:`build_variables_figure` (``front-variables.png``): the front's designs in parallel
  coordinates, one axis per gene, one line per design coloured by the first objective.
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import matplotlib
from matplotlib.figure import Figure

from services.optimisation.spacecraft_design.evaluate import OBJECTIVE_SCORES


def front_figure(front: list[dict], rows: list[dict], objectives: list[str], fmt: str) -> bytes:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    feasible = [r["objectives"] for r in rows if r["feasible"]]
    if feasible:
        ax.scatter([o[0] for o in feasible], [o[1] for o in feasible], s=8, c="0.75",
                   label="feasible designs")
    if front:
        pts = [r["objectives"] for r in front]
        # a third objective colours the front (a colour map only then: nothing to map else)
        colour = ({"c": [p[2] for p in pts], "cmap": "viridis"} if len(objectives) == 3
                  else {"c": "tab:red"})
        sc = ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=24, label="front",
                        **colour)
        if len(objectives) == 3:
            fig.colorbar(sc, ax=ax, label=f"{objectives[2]}: {OBJECTIVE_SCORES[objectives[2]]}")
    ax.set_xlabel(f"{objectives[0]}: {OBJECTIVE_SCORES[objectives[0]]}")
    ax.set_ylabel(f"{objectives[1]}: {OBJECTIVE_SCORES[objectives[1]]}")
    ax.legend(loc="lower left")
    ax.set_title("Spacecraft optimisation: the front (all scores maximised)")
    out = io.BytesIO()
    fig.savefig(out, format=fmt, dpi=100)
    plt.close(fig)
    return out.getvalue()


#: what a gene's axis shows, by the variable's field (its unit from the path: mm, m, m^3, kg)
FIELD_WORDS = {"material": "material", "shape": "shape", "quantity": "copies",
               "thickness_mm": "wall thickness (mm)", "radius_m": "radius (m)",
               "length_m": "length (m)", "width_m": "width (m)", "volume_m3": "volume (m³)",
               "mass_kg": "mass (kg)", "attachment": "attached to"}
#: each objective's score in words (the colourbar of the variables' plot)
OBJECTIVE_WORDS = {
    "casualty_expectation": "casualty score 1 / (1 + E_c / 1e-4),\nhigher is a lower casualty "
                            "expectation",
    "probability_of_no_penetration": "probability of no penetration (PNP)\nof the critical "
                                     "components",
    "total_mass_kg": "mass score 1 - components' mass / total mass,\nhigher is lighter",
    "liquid_mass_fraction": "liquid mass fraction (LMF), the demised\nshare of the "
                            "document's LMF components' mass",
    "harmful_fragments": "harmful-fragment score 1 / (1 + n),\nn the copies landing with 15 J "
                         "or more",
    "demisability_index": "demisability index, the share of all\nthe re-entering mass that "
                          "demises",
    "demise_probability": "demise probability, the fraction of the\nsampled re-entries in "
                          "which every component\nof interest demises",
    "casualty_expectation_p95": "robust casualty score 1 / (1 + p95 / 1e-4),\np95 E_c's 95th "
                                "percentile over the\nsampled re-entries",
}
#: the variables' plot files (the service's artifacts, ``--local``'s files)
VARIABLES_FILES = (("front-variables.png", "image/png", "png"),
                   ("front-variables.svg", "image/svg+xml", "svg"))


@dataclass(frozen=True)
class Gene:
    """One axis of the variables' plot: a gene of the design space."""

    path: str  # the variable's
    axis: int | None  # a position's coordinate (0, 1, 2; along an attachment 0, 1), else None
    label: str  # in words, with its unit
    lower: float
    upper: float
    choices: tuple | None = None
    integer: bool = False
    #: a position's coordinates: x, y, z in the body frame, u, v along an attachment
    letters: str = "xyz"

    @property
    def name(self) -> str:
        return self.path if self.axis is None else f"{self.path}.{self.letters[self.axis]}"

    @property
    def tick_labels(self) -> list[str]:
        """A categorical axis' ticks: its choices (an attachment's null as "none")."""
        return ["none" if c is None else str(c) for c in self.choices]

    def value(self, row: dict):
        """The design's value of this gene (a front row's ``variables``)."""
        value = row["variables"][self.path]
        return value if self.axis is None else value[self.axis]

    def height(self, row: dict) -> float:
        """The design's height on the axis, 0 (its lower end) to 1."""
        value = self.value(row)
        x = self.choices.index(value) if self.choices is not None else float(value)
        return (x - self.lower) / (self.upper - self.lower)


def genes(ds) -> list[Gene]:
    """The axes of a design space (:class:`.space.DesignSpace`), a position's three genes (two
    along an attachment: u, v) each its own; a range of one value is widened by 0.5 either
    side."""
    out = []
    components = ds.base["spacecraft"]["components"]
    for v in ds.variables:
        cid = components[v.index]["id"]
        if v.choices is not None:
            lows, highs = [0.0], [float(len(v.choices) - 1)]
        else:
            lows, highs = list(v.lower), list(v.upper)
        for k, (lo, hi) in enumerate(zip(lows, highs)):
            position = v.field == "position_m"
            letters = "uv" if v.size == 2 else "xyz"
            words = (f"position {letters[k]} (m)" + (" along\nits attachment" if v.size == 2
                                                     else "")
                     if position else FIELD_WORDS[v.field])
            if hi - lo <= 0.0:
                lo, hi = lo - 0.5, hi + 0.5
            out.append(Gene(v.path, k if position else None, f"{cid}\n{words}", lo, hi,
                            v.choices, v.is_integer, letters))
    return out


def build_variables_figure(front: list[dict], ds, objectives: list[str], case: str) -> Figure:
    """Parallel coordinates of the front's designs: one vertical axis per gene (a twin of the
    lines' axes labelled ``gene``: categorical ticks its choices, integer ticks whole numbers,
    continuous its unit), one line per design coloured by the first objective's score."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.ticker import MaxNLocator

    axes = genes(ds)
    n = len(axes)
    fig = Figure(figsize=(max(8.0, 0.55 * n + 3.0), 7.0))
    grid = fig.add_gridspec(1, 2, width_ratios=[max(n, 1), 0.3], left=0.04, right=0.9,
                            bottom=0.2, top=0.9, wspace=0.1)
    host = fig.add_subplot(grid[0])
    host.set_label("designs")
    cax = fig.add_subplot(grid[1])
    scores = [r["objectives"][0] for r in front]
    low, high = (min(scores), max(scores)) if scores else (0.0, 1.0)
    norm = Normalize(low, high if high > low else low + 1e-12)
    cmap = matplotlib.colormaps["viridis"]
    for row, score in zip(front, scores):
        host.plot(range(n), [g.height(row) for g in axes],
                  color=cmap(norm(score)), lw=1.2, alpha=0.85, label=row["design_key"])
    host.set_xlim(-0.2, n - 0.6)
    host.set_ylim(0.0, 1.0)
    host.set_yticks([])
    host.set_xticks(range(n), [g.label for g in axes], fontsize=8, rotation=90)
    for side in ("left", "right", "top", "bottom"):
        host.spines[side].set_visible(False)
    for i, gene in enumerate(axes):
        ax = host.twinx()
        ax.set_label(f"gene {gene.name}")
        for side in ("left", "top", "bottom"):
            ax.spines[side].set_visible(False)
        ax.spines["right"].set_position(("data", i))
        ax.set_ylim(gene.lower, gene.upper)
        if gene.choices is not None:
            ax.set_yticks(range(len(gene.choices)), gene.tick_labels)
        elif gene.integer:
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        else:
            ax.yaxis.set_major_locator(MaxNLocator(5))
        ax.tick_params(axis="y", labelsize=7, pad=1)
    fig.colorbar(ScalarMappable(norm, cmap), cax=cax,
                 label=f"{objectives[0]}: {OBJECTIVE_WORDS[objectives[0]]}")
    what = (f"the variables of the front's {len(front)} design{'s' if len(front) != 1 else ''}"
            if front else "no feasible design: the front is empty")
    fig.suptitle(f"{case}: {what}, one line each, coloured by the first objective's score",
                 fontsize=10)
    return fig


def front_variables_files(front: list[dict], ds, objectives: list[str], case: str) -> dict:
    """``front-variables.png`` and ``.svg``: ``{name: (media type, bytes)}``, what the service
    stores as the job's artifacts and ``demisurv optimise --local`` writes next to front.json."""
    from services.optimisation.plots import render

    fig = build_variables_figure(front, ds, objectives, case)
    return {name: (mime, render(fig, fmt)) for name, mime, fmt in VARIABLES_FILES}


def case_name(request) -> str:
    """The case a plot's title names: the spacecraft's name in its document."""
    return request.document.spacecraft.name or "spacecraft"
