"""PNG of a survivability result: flux elements on an azimuth-elevation map (colour = flux) and
the per-face structure penetration risk (matplotlib OO API, Agg backend)."""

from __future__ import annotations

import io

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure


def flux_png(result: dict) -> bytes:
    """``result``: the output of run_survivability with ``options.include_elements = true``
    (it needs ``flux_elements`` and ``structure.faces``)."""
    elements = result.get("flux_elements") or []
    faces = result.get("structure", {}).get("faces", [])
    fig = Figure(figsize=(10, 4.2), dpi=100)
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    if elements:
        az = np.array([e["azimuth_deg"] for e in elements])
        el = np.array([e["elevation_deg"] for e in elements])
        flux = np.array([e["flux_m2_yr"] for e in elements])
        pos = flux > 0
        sc = ax1.scatter(az[pos], el[pos], c=flux[pos], s=30, cmap="viridis",
                         norm=LogNorm(vmin=flux[pos].min(), vmax=flux[pos].max()))
        fig.colorbar(sc, ax=ax1, label="flux (1/m$^2$/yr, normal to direction)")
    ax1.set_xlim(-180, 180)
    ax1.set_ylim(-90, 90)
    ax1.set_xlabel("azimuth from ram (deg)")
    ax1.set_ylabel("elevation (deg)")
    ax1.set_title("vector flux elements (source directions)")
    names = [f["face"] for f in faces]
    risk = [f["penetration_probability"] for f in faces]
    ax2.bar(names, risk, color="tab:red")
    ax2.set_ylabel("structure penetration probability")
    ax2.set_ylim(0, max(1e-6, max(risk, default=0)) * 1.1)
    ax2.set_title("per-face risk")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()
