"""Errors that carry the path of the offending input field.

The gateway renders them as problem+json (422) and the CLI prints them on stderr and exits 2,
with the same text: ``<field path>: <rule>``.
"""

from __future__ import annotations

from typing import Iterable, Sequence


class InputError(ValueError):
    """Bad input that passed the schema but breaks a rule of the model (one or more fields)."""

    def __init__(self, errors: Sequence[tuple[Sequence[str | int], str]] | str,
                 loc: Sequence[str | int] = ()):
        if isinstance(errors, str):
            errors = [(tuple(loc), errors)]
        self.errors = [(tuple(path), message) for path, message in errors]
        super().__init__("; ".join(format_error(p, m) for p, m in self.errors))


def format_loc(loc: Iterable[str | int]) -> str:
    """``("objects", 2, "mass_kg")`` -> ``objects[2].mass_kg``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "(root)"


def format_error(loc: Iterable[str | int], message: str) -> str:
    return f"{format_loc(loc)}: {message}"


#: Tags of discriminated unions: pydantic puts the chosen member's tag in an error's path
#: (``("mission_sizing", "altitude_km")``); the user's document has no such field. A tag is
#: dropped at the path's start; one registered ``nested`` (a name no field has) wherever it is
#: (a union inside a request: a study's ``base``).
_UNION_TAGS: set[str] = set()
_NESTED_TAGS: set[str] = set()


def register_union_tags(*tags: str, nested: bool = False) -> None:
    (_NESTED_TAGS if nested else _UNION_TAGS).update(tags)


def pydantic_errors(exc) -> list[tuple[tuple, str]]:
    """(loc, message) pairs of a pydantic ValidationError, with FastAPI's 'body' prefix and
    union tags dropped."""
    out = []
    for err in exc.errors():
        loc = tuple(err.get("loc", ()))
        if loc and loc[0] == "body":
            loc = loc[1:]
        if loc and (loc[0] in _UNION_TAGS or loc[0] in _NESTED_TAGS):
            loc = loc[1:]  # the request's own union: what follows may be a tag-named field
        loc = tuple(part for part in loc if part not in _NESTED_TAGS)
        out.append((loc, err.get("msg", "invalid")))
    return out
