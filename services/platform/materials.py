"""The material database the service uses: built-in file, optional user file, and the database."""

from __future__ import annotations

from typing import Annotated

from pydantic import ConfigDict, Field
from sqlalchemy import select
from sqlalchemy.orm import Session

from models.materials import Material, load_material_file, material_table
from services.platform.orm import UserMaterial
from services.platform.settings import Settings
from services.platform.input_model import InputModel

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]


class MaterialIn(InputModel):
    """A material to add; SI units except strengths (MPa), as in models/data/materials.json."""

    model_config = ConfigDict(extra="forbid")

    name: Annotated[str, Field(min_length=1, max_length=80, pattern=r"^[A-Za-z0-9][A-Za-z0-9 ._+\-/()]*$")]
    density_kg_m3: Positive
    melting_temperature_k: Positive
    specific_heat_j_kg_k: Positive
    heat_of_fusion_j_kg: Positive
    emissivity: Annotated[float, Field(gt=0, le=1)]
    yield_strength_mpa: Positive
    ultimate_strength_mpa: Positive
    speed_of_sound_m_s: Positive
    brinell_hardness: Positive | None = None
    source: Annotated[str, Field(min_length=1, max_length=2000,
                                 description="where the values come from")]

    def to_material(self) -> Material:
        return Material(**self.model_dump())


def file_materials(settings: Settings) -> list[Material]:
    """The materials of the optional user file (DEMISURV_MATERIALS_FILE)."""
    return load_material_file(settings.materials_file) if settings.materials_file else []


def materials(session: Session, settings: Settings) -> dict[str, Material]:
    extra = file_materials(settings)
    extra += [Material(**row.properties) for row in session.scalars(
        select(UserMaterial).order_by(UserMaterial.name))]
    return material_table(extra)


def add_material(session: Session, settings: Settings, material: MaterialIn) -> Material:
    """Store a user material; raises KeyError if the name is taken."""
    if material.name in materials(session, settings):
        raise KeyError(material.name)
    session.add(UserMaterial(name=material.name, properties=material.model_dump()))
    session.flush()
    return material.to_material()
