"""What a spacecraft design (a decoded document, :mod:`.space`) scores: its objectives and its
constraints' relative violations, from the service's own analyses of the document. Pure given
the document, the materials and the population grid.

Three steps, each needing only the document:

* :func:`check_design` (no model run): the document expanded by its kinds' rules and its
  placement checked (services.spacecraft.placement: inside the structure, behind its walls, no
  overlaps); the components' masses and the centre of mass. A document its own rules refuse
  (a tank wall thinner than its pressure needs at the ultimate strength, a shape a kind
  refuses) or whose placement fails is infeasible and no model runs;
* :func:`evaluate_demise`: the casualty assessment of the document (re-entry of every
  fragment, services.analyses.reentry.run and the casualty risk over the population):
  E_c, the liquid-mass fraction, the harmful copies;
* :func:`evaluate_survivability`: the survivability analysis (PNP of the critical
  components' copies, the document's PNP form: the product by default).

Objectives are maximised, each in [0, 1] so the hypervolume lies in the unit cube:
``casualty_expectation`` as ``1 / (1 + E_c / 1e-4)`` (the tank problem's casualty score),
``probability_of_no_penetration`` and ``liquid_mass_fraction`` as they are, ``total_mass_kg``
(the components' described mass m) as ``1 - m / m_total``, ``harmful_fragments`` (n, the copies
landing with 15 J or more) as ``1 / (1 + n)``, ``demisability_index`` as it is: the paper's
index (Eq. (45), the LMF) over all the mass the re-entry flies, structure panels included
(:func:`models.demise.casualty.demisability_index`), where ``liquid_mass_fraction`` is the
document's LMF over its components of interest. With an uncertainty block (robust design,
:mod:`.robust`): ``demise_probability`` (every component of interest demises) as it is, and
``casualty_expectation_p95`` (E_c's 95th percentile over the N samples) as ``1 / (1 + p95 /
1e-4)``, the tank problem's robust objectives.

Violations (each >= 0, summed; 0 = holds), relative as the tank problem's:

* ``refused``: 1 when the document's own rules refuse it; ``placement``: the placement
  check's faults (every copy beyond the structure, every pair overlapping, each other error)
  over the placed copies, at most 1 (> 0 exactly when the placement check fails);
* ``mass``: ``max(0, m / max_kg - 1)``; ``centre_of_mass``: the centre's distance out of the
  box along each axis over the structure's size along it, summed;
* ``tank_pressure``: per tank ``max(0, 1 - t / t_min)`` with the thin-wall minimum at the
  material's *yield* strength (cylinder hoop ``SF p r_i / sigma_y``, sphere half of it);
* ``wheel_rotor``: per reaction wheel ``max(0, 1 - r / r_min)``, r its rotor's radius and
  ``r_min = H sqrt(c rho SF / sigma_y) / (k m)`` the smallest radius at which a rotor of its
  mass m stores its momentum H with the greatest stress within the yield strength over SF
  (models.components.reaction_wheel.minimum_rotor_radius_m);
* ``clearance``: ``max(0, 1 - g / min_m)``, g the smallest gap between two compared copies
  (services.spacecraft.clearance.smallest_gap; the check reports it and the pair);
* ``casualty_expectation``: ``max(0, E_c / max - 1)``; ``harmful_fragments``:
  ``max(0, (n - max) / max(max, 1))``; ``casualty_expectation_p95`` (robust design):
  ``max(0, p95 / max - 1)``, p95 the 95th percentile of E_c over the samples.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from models.components import constant
from models.components.reaction_wheel import minimum_rotor_radius_m
from models.components.tank import minimum_wall_m
from services.optimisation.problem import casualty_score, ranked
from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation
from services.platform.errors import InputError

#: the objectives' directions as scored (all maximised in [0, 1], module docstring)
OBJECTIVE_SCORES = {
    "casualty_expectation": "1 / (1 + E_c / 1e-4)",
    "probability_of_no_penetration": "PNP of the critical components",
    "total_mass_kg": "1 - components' mass / total mass",
    "liquid_mass_fraction": "LMF",
    "harmful_fragments": "1 / (1 + copies landing with 15 J or more)",
    "demisability_index": "demised share of all the mass the re-entry flies (Eq. (45) over "
                          "every object, structure panels included)",
    "demise_probability": "fraction of the N sampled re-entries in which every component of "
                          "interest demises",
    "casualty_expectation_p95": "1 / (1 + E_c_p95 / 1e-4), E_c_p95 the 95th percentile of E_c "
                                "over the N sampled re-entries",
}


def _part_mass(part, materials) -> float:
    from services.spacecraft.placement import mass_model

    if part.mass_kg is not None:
        return float(part.mass_kg)
    material = materials[part.wall.material if part.wall else part.material]
    return float(mass_model(part, material).own_mass())


def tank_walls(document, parts, materials, safety_factor: float | None) -> dict:
    """Per tank component id, its wall against the thin-wall minimum at the material's yield
    strength (the ``tank_pressure`` constraint): ``{"shape", "material", "meop_mpa",
    "safety_factor", "yield_strength_mpa", "inner_radius_m", "thickness_m",
    "minimum_thickness_m"}``. The violation (:func:`check_design`) and the margin
    (:mod:`.margins`) are both read from it, so they agree."""
    out = {}
    kinds = {c.id: c for c in document.spacecraft.components}
    for part in parts:
        comp = kinds.get(part.component)
        if getattr(comp, "kind", None) != "tank" or part.wall is None:
            continue
        meop = comp.meop_mpa if comp.meop_mpa is not None else constant("tank", "meop_mpa")
        sf = (safety_factor if safety_factor is not None else comp.safety_factor
              if comp.safety_factor is not None else constant("tank", "safety_factor"))
        t = part.wall.thickness_mm / 1e3
        yield_mpa = materials[part.wall.material].yield_strength_mpa
        r_i = part.radius_m - t
        out[str(part.id)] = {
            "shape": part.shape, "material": part.wall.material, "meop_mpa": float(meop),
            "safety_factor": float(sf), "yield_strength_mpa": float(yield_mpa),
            "inner_radius_m": float(r_i), "thickness_m": t,
            "minimum_thickness_m": float(minimum_wall_m(part.shape, meop, r_i, yield_mpa, sf))}
    return out


def wheel_rotors(document, parts, materials, safety_factor: float) -> dict:
    """Per reaction wheel id, its rotor against the smallest radius that stores its momentum
    with its greatest stress within ``sigma_y / SF`` (the ``wheel_rotor`` constraint):
    ``{"form", "material", "yield_strength_mpa", "safety_factor", "momentum_nms", "mass_kg",
    "radius_m", "minimum_radius_m"}``. The violation (:func:`check_design`) and the margin
    (:mod:`.margins`) are both read from it."""
    out = {}
    by_id = {str(p.id): p for p in parts}
    form, nu = constant("reaction_wheel", "rotor_form"), constant("reaction_wheel",
                                                                   "poisson_ratio")
    for comp in document.spacecraft.components:
        rotor = by_id.get(f"{comp.id}/rotor")
        if getattr(comp, "kind", None) != "reaction_wheel" or rotor is None:
            continue
        material = materials[rotor.material]
        mass = _part_mass(rotor, materials)
        r_min = minimum_rotor_radius_m(form, comp.angular_momentum_nms, mass,
                                       material.density_kg_m3,
                                       material.yield_strength_mpa / safety_factor, nu)
        out[str(comp.id)] = {
            "form": form, "material": rotor.material,
            "yield_strength_mpa": float(material.yield_strength_mpa),
            "safety_factor": float(safety_factor),
            "momentum_nms": float(comp.angular_momentum_nms), "mass_kg": mass,
            "radius_m": float(rotor.radius_m), "minimum_radius_m": r_min}
    return out


def clearance_gap(parts) -> dict | None:
    """The smallest gap between the compared copies (the ``clearance`` constraint;
    services.spacecraft.clearance): ``{"gap_m", "between"}``, None when fewer than two are
    compared."""
    from services.spacecraft.clearance import smallest_gap

    gap = smallest_gap(parts)
    return None if gap is None else {"gap_m": gap.gap_m, "between": list(gap.between)}


def check_design(request: SpacecraftOptimisation, doc: dict, materials: Mapping) -> dict:
    """The model-free half (module docstring): ``{"ok", "violations", "mass_kg",
    "mass_by_kind_kg", "centre_of_mass_m", "errors"}``."""
    return checked(request, doc, materials)[0]


def checked(request: SpacecraftOptimisation, doc: dict, materials: Mapping) -> tuple:
    """``(check, expansion)``: :func:`check_design`'s figures and, when the document passes,
    its checked expansion (what services.spacecraft.checks.expanded returns), which the
    models' inputs are then built from without expanding and placing it again (about a
    millisecond each)."""
    from services.spacecraft.expand import expand
    from services.spacecraft.placement import check_placement

    try:
        expansion = expand(doc, materials)
    except InputError as exc:
        return {"ok": False, "violations": {"refused": 1.0},
                "errors": [str(e[1]) for e in exc.errors][:5]}, None
    parts = expansion.parts
    placement = check_placement(expansion.document, parts, materials)
    if not placement.errors:
        expansion.warnings.extend(placement.warnings)
    copies = sum(p.quantity for p in parts if p.positions_m) or 1
    # every copy out of the structure and every pair overlapping counts, so more copies out
    # make a larger violation, which leads the search back in
    violations = ({"placement": min(1.0, placement.faults / copies)}
                  if placement.errors else {})
    kind_of = {c.id: getattr(c, "kind", "shape") for c in expansion.document.spacecraft.components}
    by_kind: dict[str, float] = {}
    for p in parts:
        kind = kind_of.get(p.component, "shape")
        by_kind[kind] = by_kind.get(kind, 0.0) + _part_mass(p, materials) * p.quantity
    mass = sum(by_kind.values())
    com = placement.centre_of_mass_m
    size = expansion.document.spacecraft.structure.size_m or (1.0, 1.0, 1.0)
    figures: dict = {}  # what a constraint measured, beside its violation
    for c in request.constraints:
        if c.type == "mass":
            m = by_kind.get(c.component_kind, 0.0) if c.component_kind else mass
            violations["mass" + (f":{c.component_kind}" if c.component_kind else "")] = max(
                0.0, m / c.max_kg - 1.0)
        elif c.type == "centre_of_mass" and com is not None:
            violations["centre_of_mass"] = sum(
                max(0.0, lo - x, x - hi) / s for x, lo, hi, s in zip(com, c.min_m, c.max_m, size))
        elif c.type == "tank_pressure":
            figures["tank_walls"] = tank_walls(expansion.document, parts, materials,
                                               c.safety_factor)
            violations.update({f"tank_pressure:{k}": max(0.0, 1.0 - w["thickness_m"]
                                                         / w["minimum_thickness_m"])
                               for k, w in figures["tank_walls"].items()})
        elif c.type == "wheel_rotor":
            figures["wheel_rotors"] = wheel_rotors(expansion.document, parts, materials,
                                                   c.safety_factor)
            violations.update({f"wheel_rotor:{k}": max(0.0, 1.0 - w["radius_m"]
                                                       / w["minimum_radius_m"])
                               for k, w in figures["wheel_rotors"].items()})
        elif c.type == "clearance" and not placement.errors:
            gap = figures["smallest_gap"] = clearance_gap(parts)
            if gap is not None:  # fewer than two copies compared: no gap to hold
                violations["clearance"] = max(0.0, 1.0 - gap["gap_m"] / c.min_m)
    check = {"ok": not placement.errors, "violations": violations, "mass_kg": mass,
             "mass_by_kind_kg": by_kind,
             "centre_of_mass_m": None if com is None else list(com),
             "errors": [m for _, m in placement.errors][:5]} | figures
    return check, None if placement.errors else expansion


def _reentry(doc: dict, materials: Mapping, expansion=None):
    """The document's re-entry request, checked and simulated once."""
    from services.analyses.reentry.run import simulated
    from services.spacecraft.checks import reentry_inputs

    _, config = reentry_inputs(doc, materials, casualty=True, expansion=expansion)
    return config, simulated(config, materials)


def evaluate_demise(doc: dict, materials: Mapping, grid, expansion=None) -> dict:
    """The casualty assessment's figures of the document (module docstring). One simulation:
    the step-halving rerun that a re-entry analysis adds to its provenance would double the
    optimiser's cost; the front's designs are checked with it (:func:`demise_convergence`)."""
    from models.casualty import population
    from models.demise.casualty import demisability_index, flown_mass_kg
    from services.analyses.casualty.risk import casualty_risk

    config, run = _reentry(doc, materials, expansion)
    risk = casualty_risk(config, run.document, grid or population.default_grid())
    masses = ((r.initial_mass_kg, r.final_mass_kg, r.quantity) for r in run.result.objects)
    return {"casualty_expectation": float(risk["casualty_expectation"]),
            "casualty_area_m2": float(risk["total_casualty_area_m2"]),
            "liquid_mass_fraction": float(run.document["liquid_mass_fraction"]),
            "harmful_copies": int(risk["outcomes"]["lands_harmful"]),
            "demisability_index": float(demisability_index(masses, flown_mass_kg(run.craft)))}


def demise_convergence(doc: dict, materials: Mapping) -> dict:
    """The step-halving check of the document's re-entry (models.demise.convergence, MODELS.md
    3.9), what a re-entry analysis of the exported design reports in its provenance."""
    from models.demise.convergence import step_halving_check

    _, run = _reentry(doc, materials)
    return step_halving_check(run.craft, run.initial, run.options, run.coef, run.result,
                              run.lmf_ids)


def evaluate_survivability(doc: dict, materials: Mapping, expansion=None) -> dict:
    """PNP of the document's critical components (the survivability analysis' components
    half: the structure's own penetration, the provenance and the summary are not needed)."""
    from services.analyses.survivability.run import components_penetration
    from services.spacecraft.checks import survivability_inputs

    _, req = survivability_inputs(doc, materials, expansion)
    result = components_penetration(req, dict(materials))[2]
    return {"probability_of_no_penetration": float(result["pnp"]),
            "pnp_clipped": bool(result["pnp_clipped"])}


def harmful_score(copies: int) -> float:
    """The ``harmful_fragments`` objective's score, ``1 / (1 + n)``: 1 when no copy lands
    harmful, falling towards 0 as more do."""
    return 1.0 / (1.0 + copies)


def objective_score(name: str, figure: Callable[[str], float]) -> float:
    """One objective as scored (maximised, in [0, 1]; module docstring) from ``figure(f)``,
    the design's figure ``f``: ``casualty_expectation``, ``probability_of_no_penetration``,
    ``liquid_mass_fraction``, ``harmful_copies``, ``demisability_index`` or
    ``mass_share`` (the components' mass over the total), and with robust design
    ``demise_probability`` and ``casualty_expectation_p95``."""
    if name in ("casualty_expectation", "casualty_expectation_p95"):
        return casualty_score(figure(name))
    if name == "harmful_fragments":
        return harmful_score(figure("harmful_copies"))
    if name == "total_mass_kg":
        return max(0.0, 1.0 - figure("mass_share"))
    return figure(name)  # PNP, LMF, the demisability index and P(demise): scores as they are


def ranked_scores(request: SpacecraftOptimisation, scores: list) -> list:
    """Scores (in the request's objectives order) on their ``resolution`` grids, as the tank
    problem ranks its LMF (:func:`..problem.ranked`): what the search and the front compare
    (None, a refused design's, stays None)."""
    return [None if value is None else ranked(value, request.resolution.get(name, 0.0))
            for name, value in zip(request.objectives, scores, strict=True)]


def robust_figures(robust: dict | None) -> dict:
    """The robust statistics the objectives and constraints read (none without robust
    design)."""
    return {} if robust is None else {
        "demise_probability": robust["demise_probability"],
        "casualty_expectation_p95": robust["casualty_expectation_p95"]}


def objective_values(request: SpacecraftOptimisation, check: dict, demise: dict,
                     survivability: dict, total_mass_kg: float,
                     robust: dict | None = None) -> list[float]:
    """The objectives as scored (maximised, in [0, 1]), in the request's order, each on its
    ``resolution`` grid (exact by default)."""
    figures = (demise | survivability | {"mass_share": check["mass_kg"] / total_mass_kg}
               | robust_figures(robust))
    return ranked_scores(request, [objective_score(name, figures.__getitem__)
                                   for name in request.objectives])


def casualty_violations(request: SpacecraftOptimisation, demise: dict,
                        robust: dict | None = None) -> dict:
    """The casualty constraints' violations (module docstring), the robust one from the
    statistics over the samples."""
    out = {}
    for c in request.constraints:
        if c.type == "casualty_expectation":
            out["casualty_expectation"] = max(0.0, demise["casualty_expectation"] / c.max - 1.0)
        elif c.type == "casualty_expectation_p95":
            out["casualty_expectation_p95"] = max(
                0.0, robust["casualty_expectation_p95"] / c.max - 1.0)
        elif c.type == "harmful_fragments":
            out["harmful_fragments"] = max(0.0, (demise["harmful_copies"] - c.max) / max(c.max, 1))
    return out


def evaluate_design(request: SpacecraftOptimisation, doc: dict, materials: Mapping,
                    grid=None, samples=None) -> dict:
    """Every half of a decoded document and its scores: ``{"feasible", "objectives",
    "constraint_violation", "violations", "check", "demise", "survivability"}``
    (each objective None when the document is refused or its placement fails) and, with
    robust design ``"robust"``, the statistics over the samples (None when the document fails
    its check; ``samples``: the problem's, :func:`.robust.problem_samples`, else made here)."""
    check, expansion = checked(request, doc, materials)
    demise = survivability = robust = None
    violations = dict(check["violations"])
    objectives = [None] * len(request.objectives)
    if check["ok"]:
        demise = evaluate_demise(doc, materials, grid, expansion)
        if request.uncertainty is not None:
            from services.optimisation.spacecraft_design import robust as sampled

            if samples is None:
                samples = sampled.problem_samples(request, materials, grid)
            robust = sampled.design_statistics(samples, doc, materials, expansion)
        survivability = evaluate_survivability(doc, materials, expansion)
        violations |= casualty_violations(request, demise, robust)
        objectives = objective_values(request, check, demise, survivability,
                                      float(doc["spacecraft"]["mass_kg"]), robust)
    violation = float(sum(violations.values()))
    return {"feasible": check["ok"] and violation == 0.0,
            "objectives": objectives, "constraint_violation": violation,
            "violations": violations, "check": check, "demise": demise,
            "survivability": survivability} | (
                {} if request.uncertainty is None else {"robust": robust})


def fitness(row: Mapping) -> list:
    """The optimiser's view: [objectives..., violation] (None objectives when refused)."""
    return [*row["objectives"], row["constraint_violation"]]
