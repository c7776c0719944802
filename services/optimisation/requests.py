"""The body of ``POST /v1/optimisations``: a tank scenario (:class:`.scenario.Scenario`, the
problem of MODELS.md 6) or a spacecraft optimisation input (``"kind": "spacecraft"``,
:class:`.spacecraft_design.schema.SpacecraftOptimisation`, issue 24), told apart by ``kind``.
Imports no model kernel: the gateway validates it."""

from __future__ import annotations

from typing import Annotated, Union

from pydantic import Discriminator, Tag

from services.optimisation.scenario import Scenario
from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation
from services.platform.errors import register_union_tags

TANK, SPACECRAFT = "tank_scenario", "spacecraft_optimisation"
register_union_tags(TANK, SPACECRAFT, nested=True)  # no field has these names


def is_spacecraft(body) -> bool:
    """A spacecraft optimisation input (a model or its JSON), not a tank scenario."""
    if isinstance(body, SpacecraftOptimisation):
        return True
    return isinstance(body, dict) and body.get("kind") == "spacecraft"


def _variant(value) -> str:
    return SPACECRAFT if is_spacecraft(value) else TANK


OptimisationRequest = Annotated[Union[Annotated[Scenario, Tag(TANK)],
                                      Annotated[SpacecraftOptimisation, Tag(SPACECRAFT)]],
                                Discriminator(_variant)]
