from __future__ import annotations

from typing import Literal
from urllib.parse import quote

from fastapi import APIRouter, HTTPException, Response

from api.auth import PrincipalDep
from api.deps import SessionDep, SettingsDep
from api.problems import PROBLEM_RESPONSES
from services.platform.materials import (MaterialIn, MaterialNameTaken, add_material,
                                         file_materials, materials)

router = APIRouter(prefix="/v1/materials", tags=["materials"])


class MaterialOut(MaterialIn):
    builtin: bool = False
    #: builtin (models/data), operator (the deployment's file): read-only, shared by every
    #: key; user: added by this key, its own
    origin: Literal["builtin", "operator", "user"] = "user"


def _out(settings, table) -> list[MaterialOut]:
    from models.materials import builtin_materials

    builtin = {m.name for m in builtin_materials()}
    operator = {m.name for m in file_materials(settings)}
    return [MaterialOut(**m.to_dict(), builtin=m.name in builtin,
                        origin="builtin" if m.name in builtin else
                        "operator" if m.name in operator else "user")
            for m in table.values()]


@router.get("", summary="The materials this key can use: built-in, the operator's and its own")
def list_materials(session: SessionDep, settings: SettingsDep,
                   principal: PrincipalDep) -> list[MaterialOut]:
    return _out(settings, materials(session, settings, principal.key_id))


@router.get("/{name}", summary="One material", responses={404: {"description": "unknown"}})
def get_material(name: str, session: SessionDep, settings: SettingsDep,
                 principal: PrincipalDep) -> MaterialOut:
    table = materials(session, settings, principal.key_id)
    if name not in table:
        raise HTTPException(404, f"no material named {name!r}")
    return _out(settings, {name: table[name]})[0]


@router.post("", status_code=201,
             summary="Add a material of this key (its jobs can use it; other keys do not see "
                     "it)",
             responses={**PROBLEM_RESPONSES,
                        409: {"description": "the name is built-in, the operator's, or this "
                                             "key's already"}})
def post_material(body: MaterialIn, response: Response, session: SessionDep,
                  settings: SettingsDep, principal: PrincipalDep) -> MaterialOut:
    try:
        material = add_material(session, settings, principal.key_id, body)  # commits
    except MaterialNameTaken:
        raise HTTPException(409, f"a material named {body.name!r} exists already") from None
    response.headers["Location"] = f"/v1/materials/{quote(material.name)}"
    return _out(settings, {material.name: material})[0]
