"""What the tests of the optimisation wing share: the reference scenario and a way to vary it."""

import json

from services.optimisation.scenario import Scenario

#: The reference scenario of MODELS.md 6 (2000 kg, 10 years, at most 3 tanks).
REFERENCE_SCENARIO = {
    "spacecraft": {"mass_kg": 2000, "density_kg_m3": 100,
                   "wall": {"material": "Al-6061-T6", "thickness_mm": 3, "type": "single"}},
    "orbit": {"altitude_km": 800, "inclination_deg": 98},
    "mission": {"lifetime_years": 10},
    "design_space": {"materials": ["Al-6061-T6", "Ti-6Al-4V", "A316"],
                     "tanks": {"min": 1, "max": 3}, "thickness_mm": {"min": 0.5, "max": 5},
                     "shapes": ["sphere", "cylinder"]},
    "optimiser": {"population": 80, "generations": 60, "crossover_probability": 0.9,
                  "mutation_probability": 0.05, "seed": 1},
}
#: A dense small spacecraft (2000 kg at 2000 kg/m^3: a 1 m cube) where only one tank fits.
DENSE = {"spacecraft": {"density_kg_m3": 2000}}


def with_blocks(base: dict, **blocks) -> Scenario:
    """``base`` with each named block updated (a copy)."""
    data = json.loads(json.dumps(base))
    for name, value in blocks.items():
        data.setdefault(name, {}).update(value)
    return Scenario.model_validate(data)
