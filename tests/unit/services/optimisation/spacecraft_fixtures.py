"""What the tests of the spacecraft optimisation input share: its examples and a way to vary
them."""

import json
import pathlib

from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation

EXAMPLES = pathlib.Path(__file__).parents[4] / "examples" / "optimisation"


def example(name: str = "spacecraft-28", **changes) -> dict:
    """The example ``examples/optimisation/<name>.json`` with top-level fields replaced."""
    data = json.loads((EXAMPLES / f"{name}.json").read_text())
    data.update(changes)
    return data


def request_of(data: dict) -> SpacecraftOptimisation:
    return SpacecraftOptimisation.model_validate(data)
