"""How far each front design is inside each constraint of the request: the value, the limit and
the relative margin, in words an engineer can read. Pure given the design's row (its check and
demise figures), its document and the materials.

The margin is positive inside the limit, 0 on it, negative past it, and is the negative of the
constraint's relative violation (:mod:`.evaluate`) past it, computed from the same ratio, so that
``margin >= 0`` exactly where the violation is 0:

* ``mass``: ``1 - m / max_kg`` (104.2 kg of at most 120 kg: 0.132);
* ``centre_of_mass``: the smallest distance from the centre to the box's faces, each over the
  structure's size along its axis (negative outside the box: the farthest it is out);
* ``tank_pressure``: per tank ``t / t_min - 1``, t_min the thin-wall minimum at the material's
  yield strength with the constraint's safety factor (:func:`.evaluate.tank_walls`);
* ``wheel_rotor``: per wheel ``r / r_min - 1``, r_min the smallest rotor radius that stores its
  momentum within the yield strength over the constraint's factor
  (:func:`.evaluate.wheel_rotors`);
* ``clearance``: ``g / min_m - 1``, g the smallest gap between two compared copies
  (:func:`.evaluate.clearance_gap`);
* ``casualty_expectation``: ``1 - E_c / max``;
* ``harmful_fragments``: ``(max - n) / max(max, 1)``, n the copies landing harmful;
* ``casualty_expectation_p95`` (robust design): ``1 - p95 / max``, p95 the 95th percentile of
  E_c over the samples (the row's ``robust`` statistics), with its distribution-free interval.

Each margin is keyed as the constraint's violation is (``mass:tank``, ``tank_pressure:tank1``)
and read from the figures the check measured for it (``tank_walls``, ``wheel_rotors``,
``smallest_gap`` of the row's check), so the two agree and nothing is measured twice. A
request naming a constraint twice is refused at the gateway (:mod:`.checks`); were it not,
the last one's margin would stand, as its violation does.
"""

from __future__ import annotations

from collections.abc import Mapping

from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation

AXES = "xyz"


def _side(margin: float, inside: str, outside: str) -> str:
    return inside if margin >= 0.0 else outside


def mass_margin(constraint, mass_kg: float) -> dict:
    """The described mass (or one kind's) against ``max_kg``."""
    kind = constraint.component_kind
    margin = 1.0 - mass_kg / constraint.max_kg
    what = f"the {kind} components' mass" if kind else "the components' mass"
    return {"constraint": "mass" + (f":{kind}" if kind else ""), "bound": "at most",
            "value": mass_kg, "limit": constraint.max_kg, "unit": "kg", "margin": margin,
            "means": f"{what} {mass_kg:.4g} kg of at most {constraint.max_kg:.4g} kg: "
                     f"{abs(margin):.1%} of the limit "
                     f"{_side(margin, 'to spare', 'over it')}"}


def centre_of_mass_margin(constraint, centre_m, size_m) -> dict:
    """The centre of mass against the box: its smallest distance to a face over the structure's
    size along that face's axis (negative outside)."""
    limit = {"min": list(constraint.min_m), "max": list(constraint.max_m)}
    entry = {"constraint": "centre_of_mass", "bound": "inside", "limit": limit, "unit": "m"}
    if centre_m is None:  # no placed component: no centre, and no violation either
        return entry | {"value": None, "margin": None,
                        "means": "no component is placed: the spacecraft has no centre of "
                                 "mass to hold in the box"}
    faces = [((x - lo) / s, a, "lower", lo, x - lo)
             for a, (x, lo, s) in enumerate(zip(centre_m, constraint.min_m, size_m))]
    faces += [((hi - x) / s, a, "upper", hi, hi - x)
              for a, (x, hi, s) in enumerate(zip(centre_m, constraint.max_m, size_m))]
    margin, axis, which, face, distance = min(faces)
    centre = ", ".join(f"{x:.4g}" for x in centre_m)
    return entry | {
        "value": list(centre_m), "margin": margin,
        "means": f"centre of mass ({centre}) m, {abs(distance):.3g} m "
                 f"{_side(margin, 'inside', 'outside')} the box's {which} {AXES[axis]} face "
                 f"({AXES[axis]} = {face:g} m): {abs(margin):.3g} of the structure's "
                 f"{size_m[axis]:.4g} m along {AXES[axis]}"}


def tank_pressure_margin(tank_id: str, wall: dict) -> dict:
    """A tank's wall against its thin-wall minimum at the yield strength."""
    t, t_min = wall["thickness_m"], wall["minimum_thickness_m"]
    margin = t / t_min - 1.0
    return {"constraint": f"tank_pressure:{tank_id}", "bound": "at least",
            "value": t * 1e3, "limit": t_min * 1e3, "unit": "mm", "margin": margin,
            "means": f"tank {tank_id}'s wall {t * 1e3:.4g} mm of the {t_min * 1e3:.4g} mm its "
                     f"MEOP {wall['meop_mpa']:g} MPa x safety factor "
                     f"{wall['safety_factor']:g} needs at {wall['material']}'s yield strength "
                     f"{wall['yield_strength_mpa']:g} MPa ({wall['shape']}, inner radius "
                     f"{wall['inner_radius_m']:.4g} m): {abs(margin):.1%} "
                     f"{_side(margin, 'thicker', 'thinner')} than needed"}


def wheel_rotor_margin(wheel_id: str, rotor: dict) -> dict:
    """A wheel's rotor radius against the smallest that holds its momentum within strength."""
    r, r_min = rotor["radius_m"], rotor["minimum_radius_m"]
    margin = r / r_min - 1.0
    return {"constraint": f"wheel_rotor:{wheel_id}", "bound": "at least", "value": r,
            "limit": r_min, "unit": "m", "margin": margin,
            "means": f"wheel {wheel_id}'s {rotor['mass_kg']:.4g} kg {rotor['material']} "
                     f"{rotor['form']} rotor, radius {r:.4g} m, of the {r_min:.4g} m at which it "
                     f"stores {rotor['momentum_nms']:g} N m s within its yield strength "
                     f"{rotor['yield_strength_mpa']:g} MPa / {rotor['safety_factor']:g}: "
                     f"{abs(margin):.1%} {_side(margin, 'larger', 'smaller')} than needed"}


def clearance_margin(constraint, gap: dict | None) -> dict:
    """The smallest gap between two compared copies against ``min_m``."""
    entry = {"constraint": "clearance", "bound": "at least", "limit": constraint.min_m,
             "unit": "m"}
    if gap is None:  # fewer than two copies compared: no gap, and no violation either
        return entry | {"value": None, "margin": None,
                        "means": "fewer than two placed copies share a container: no gap "
                                 "to hold"}
    g, (a, b) = gap["gap_m"], gap["between"]
    margin = g / constraint.min_m - 1.0
    return entry | {"value": g, "margin": margin,
                    "means": f"the smallest gap, between {a} and {b}, {g:.4g} m of at least "
                             f"{constraint.min_m:g} m: {abs(margin):.1%} "
                             f"{_side(margin, 'wider', 'narrower')} than asked"}


def casualty_margin(constraint, casualty_expectation: float) -> dict:
    margin = 1.0 - casualty_expectation / constraint.max
    return {"constraint": "casualty_expectation", "bound": "at most",
            "value": casualty_expectation, "limit": constraint.max, "unit": "dimensionless",
            "margin": margin,
            "means": f"casualty expectation E_c {casualty_expectation:.3g} of at most "
                     f"{constraint.max:.3g}: {abs(margin):.1%} of the limit "
                     f"{_side(margin, 'to spare', 'over it')}"}


def casualty_p95_margin(constraint, robust: dict) -> dict:
    """E_c's 95th percentile over the samples against ``max`` (robust design)."""
    p95 = robust["casualty_expectation_p95"]
    low, high = robust["casualty_expectation_p95_interval"]
    margin = 1.0 - p95 / constraint.max
    interval = (f"95 % interval {low:.3g} to " + ("unbounded" if high is None else f"{high:.3g}")
                + f" over {robust['samples']} samples" if low is not None
                else f"{robust['samples']} samples")
    return {"constraint": "casualty_expectation_p95", "bound": "at most", "value": p95,
            "limit": constraint.max, "unit": "dimensionless", "margin": margin,
            "means": f"E_c's 95th percentile over the sampled re-entries {p95:.3g} ({interval})"
                     f" of at most {constraint.max:.3g}: {abs(margin):.1%} of the limit "
                     f"{_side(margin, 'to spare', 'over it')}"}


def harmful_margin(constraint, harmful_copies: int) -> dict:
    n, most = int(harmful_copies), constraint.max
    margin = (most - n) / max(most, 1)
    return {"constraint": "harmful_fragments", "bound": "at most", "value": n, "limit": most,
            "unit": "copies", "margin": margin,
            "means": f"{n} cop{'y lands' if n == 1 else 'ies land'} with a harmful impact "
                     f"energy (15 J or more) of at most {most}: "
                     + (f"{most - n} to spare" if n <= most else f"{n - most} too many")}


def design_margins(request: SpacecraftOptimisation, row: Mapping, materials: Mapping) -> list:
    """Every constraint's margin of an evaluated, placed design (a front row: its ``check``,
    ``demise``, ``document`` and with robust design ``robust``), in the request's order
    (module docstring)."""
    expansion = None
    if any(c.type == "centre_of_mass" for c in request.constraints):
        from services.spacecraft.expand import expand  # the structure's size, as checked

        expansion = expand(row["document"], materials)
    check, demise = row["check"], row.get("demise") or {}
    out: dict[str, dict] = {}
    for c in request.constraints:
        if c.type == "mass":
            m = check["mass_by_kind_kg"].get(c.component_kind, 0.0) if c.component_kind \
                else check["mass_kg"]
            entries = [mass_margin(c, m)]
        elif c.type == "centre_of_mass":
            size = expansion.document.spacecraft.structure.size_m or (1.0, 1.0, 1.0)
            entries = [centre_of_mass_margin(c, check["centre_of_mass_m"], size)]
        elif c.type == "tank_pressure":
            entries = [tank_pressure_margin(k, w) for k, w in check["tank_walls"].items()]
        elif c.type == "wheel_rotor":
            entries = [wheel_rotor_margin(k, w) for k, w in check["wheel_rotors"].items()]
        elif c.type == "clearance":
            entries = [clearance_margin(c, check["smallest_gap"])]
        elif c.type == "casualty_expectation":
            entries = [casualty_margin(c, demise["casualty_expectation"])]
        elif c.type == "casualty_expectation_p95":
            entries = [casualty_p95_margin(c, row["robust"])]
        else:
            entries = [harmful_margin(c, demise["harmful_copies"])]
        for e in entries:
            out.pop(e["constraint"], None)  # a repeated key: the last constraint's, as its violation
            out[e["constraint"]] = e
    return list(out.values())
