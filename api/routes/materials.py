from __future__ import annotations

from fastapi import APIRouter, HTTPException, Response

from api.deps import SessionDep, SettingsDep
from api.problems import PROBLEM_RESPONSES
from services.platform.materials import MaterialIn, add_material, materials

router = APIRouter(prefix="/v1/materials", tags=["materials"])


class MaterialOut(MaterialIn):
    builtin: bool = False


@router.get("", summary="The material database (built-in and user-added)")
def list_materials(session: SessionDep, settings: SettingsDep) -> list[MaterialOut]:
    from models.materials import builtin_materials

    builtin = {m.name for m in builtin_materials()}
    return [MaterialOut(**m.to_dict(), builtin=m.name in builtin)
            for m in materials(session, settings).values()]


@router.get("/{name}", summary="One material", responses={404: {"description": "unknown"}})
def get_material(name: str, session: SessionDep, settings: SettingsDep) -> MaterialOut:
    table = materials(session, settings)
    if name not in table:
        raise HTTPException(404, f"no material named {name!r}")
    return MaterialOut(**table[name].to_dict())


@router.post("", status_code=201, summary="Add a material",
             responses={**PROBLEM_RESPONSES, 409: {"description": "name taken"}})
def post_material(body: MaterialIn, response: Response, session: SessionDep,
                  settings: SettingsDep) -> MaterialOut:
    try:
        material = add_material(session, settings, body)
    except KeyError:
        raise HTTPException(409, f"a material named {body.name!r} exists already") from None
    response.headers["Location"] = f"/v1/materials/{material.name}"
    return MaterialOut(**material.to_dict())
