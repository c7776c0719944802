"""Plots of a re-entry campaign's result (``GET /v1/reentry-campaigns/{id}/plots/{name}``):

* ``survival`` - each fragment's survival probability with its 95 % Wilson interval;
* ``casualty_expectation`` - the histogram of the samples' E_c (log scale; samples with E_c = 0,
  which a log axis cannot show, are counted in the title) with the 1e-4 limit and the 95th
  percentile marked;
* ``convergence`` - each fragment's survival probability and interval against N;
* ``sensitivity`` - a tornado chart: Spearman's rank correlation of E_c (and of each fragment's
  survival) with each input, largest first.

Matplotlib's object-oriented API (no pyplot state); SVG output without dates.
"""

from __future__ import annotations

import io

import matplotlib
from matplotlib.figure import Figure

matplotlib.rcParams["svg.hashsalt"] = "demisurv"
FORMATS = {"png": "image/png", "svg": "image/svg+xml"}
NAMES = ("survival", "casualty_expectation", "convergence", "sensitivity")


def _render(fig: Figure, fmt: str) -> bytes:
    out = io.BytesIO()
    fig.savefig(out, format=fmt, dpi=110, metadata={"Date": None} if fmt == "svg" else None)
    return out.getvalue()


def _label(f: dict) -> str:
    return f"{f['name']} ({f['id']})"


def survival_figure(result: dict) -> Figure:
    frags = result["fragments"]
    fig = Figure(figsize=(7, 0.5 + 0.45 * max(len(frags), 2)))
    ax = fig.add_subplot()
    for i, f in enumerate(frags):
        lo, hi = f["survival_interval"]
        p = f["survival_probability"]
        ax.errorbar([p], [i], xerr=[[p - lo], [hi - p]], fmt="o", color="#1f77b4", capsize=4)
    ax.set_yticks(range(len(frags)), [_label(f) for f in frags])
    ax.set_xlim(-0.02, 1.02)
    ax.set_xlabel("probability of surviving to the ground (95 % Wilson interval)")
    ax.set_title(f"Survival per fragment, {result['samples']} samples ({result['method']})")
    ax.invert_yaxis()
    fig.tight_layout()
    return fig


def casualty_figure(result: dict, ec_values) -> Figure:
    fig = Figure(figsize=(7, 4))
    ax = fig.add_subplot()
    ec = [v for v in ec_values if v > 0]
    summary = result["casualty_expectation"]
    # log-spaced bins over the samples' range and the limit, so both are always in view
    lo = min([*ec, summary["limit"]]) / 3
    hi = max([*ec, summary["limit"]]) * 3
    ax.set_xscale("log")
    ax.set_xlim(lo, hi)
    if ec:
        ax.hist(ec, bins=[lo * (hi / lo) ** (i / 50) for i in range(51)], color="#8da0cb",
                edgecolor="#4c5d8a")
    zero = len(ec_values) - len(ec)
    ax.axvline(summary["limit"], color="#d62728", label="limit 1e-4")
    if summary["p95"]:
        ax.axvline(summary["p95"], color="#2ca02c", linestyle="--",
                   label=f"95th percentile {summary['p95']:.3g}")
    ax.set_xlabel("casualty expectation E_c")
    ax.set_ylabel("samples")
    ax.set_title(f"E_c over {result['samples']} samples; P(E_c > 1e-4) = "
                 f"{summary['probability_above_limit']:.3f}"
                 + (f"; {zero} samples with E_c = 0" if zero else ""))
    ax.legend()
    fig.tight_layout()
    return fig


def convergence_figure(result: dict) -> Figure:
    fig = Figure(figsize=(7, 4))
    ax = fig.add_subplot()
    conv = result["convergence"]
    n = conv["samples"]
    for f, row in zip(result["fragments"], conv["fragments"]):
        lo = [i[0] for i in row["survival_interval"]]
        hi = [i[1] for i in row["survival_interval"]]
        line, = ax.plot(n, row["survival_probability"], marker="o", label=_label(f))
        ax.fill_between(n, lo, hi, color=line.get_color(), alpha=0.2)
    ax.set_xscale("log")
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("samples N")
    ax.set_ylabel("survival probability (95 % interval)")
    ax.set_title("Convergence against N")
    ax.legend(fontsize="small")
    fig.tight_layout()
    return fig


def sensitivity_figure(result: dict) -> Figure:
    outputs = [("E_c", result["sensitivity"]["outputs"]["casualty_expectation"])]
    outputs += [(f"survival of {_label(f)}", f["sensitivity"]["survived"])
                for f in result["fragments"]]
    outputs = [(name, row) for name, row in outputs if any(v is not None for v in row.values())]
    fig = Figure(figsize=(8, 1.2 + 2.2 * max(len(outputs), 1)))
    if not outputs:
        ax = fig.add_subplot()
        ax.text(0.5, 0.5, "no output varies over the samples", ha="center", va="center")
        ax.set_axis_off()
        return fig
    for k, (name, row) in enumerate(outputs):
        ax = fig.add_subplot(len(outputs), 1, k + 1)
        items = sorted(row.items(), key=lambda kv: -abs(kv[1] or 0.0))
        values = [v or 0.0 for _, v in items]
        ax.barh(range(len(items)), values,
                color=["#d62728" if v > 0 else "#1f77b4" for v in values])
        ax.set_yticks(range(len(items)), [p for p, _ in items], fontsize="small")
        ax.invert_yaxis()
        ax.axvline(0, color="black", linewidth=0.8)
        ax.set_xlim(-1, 1)
        ax.set_title(f"{name}: Spearman rank correlation with each input", fontsize="medium")
    fig.tight_layout()
    return fig


def campaign_figures(result: dict, ec_values) -> dict[str, tuple[str, bytes]]:
    """Every plot in PNG and SVG, as job artifacts (``<name>.<format>``)."""
    figures = {"survival": survival_figure(result),
               "casualty_expectation": casualty_figure(result, ec_values),
               "convergence": convergence_figure(result),
               "sensitivity": sensitivity_figure(result)}
    return {f"{name}.{fmt}": (media, _render(fig, fmt))
            for name, fig in figures.items() for fmt, media in FORMATS.items()}
