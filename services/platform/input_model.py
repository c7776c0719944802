"""The base of every request model: what the gateway and the CLI accept as input.

* unknown fields are refused (``extra="forbid"``);
* numbers and booleans are strict: ``"4085"`` or ``true`` for a number, ``1`` or ``"yes"``
  for a boolean, ``2.5`` for an integer are refused, not coerced (``2.0`` is the integer 2, as
  in JSON Schema);
* every float is finite (NaN and Infinity, which Python's JSON parser accepts as tokens, are
  refused);
* every string is at most :data:`MAX_STRING_LENGTH` characters (unless its field says
  otherwise) and free of NUL and of unpaired surrogates, which PostgreSQL cannot store;
* every list or mapping holds at most :data:`MAX_ITEMS` items (unless its field says
  otherwise), so that no request is larger than the checks after it can afford.

The rules are applied to the model's pydantic-core schema once, when the class is built, so they
hold for every field of every subclass without repeating them on each field; those a JSON
Schema can express (``maxLength``, ``pattern``, ``maxItems``) appear in the OpenAPI document.
"""

from __future__ import annotations

import re
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, GetCoreSchemaHandler
from pydantic_core import PydanticCustomError, core_schema

#: Default longest string (names, ids, material names, paths): a field may allow more.
MAX_STRING_LENGTH = 200
#: Default most items of a list or mapping: a field may allow more or fewer.
MAX_ITEMS = 10_000

#: Characters no string may hold: NUL, and surrogates (in a valid string they come in pairs
#: that Python decodes to one character, so any left is unpaired).
_FORBIDDEN = re.compile("[\x00\ud800-\udfff]")
#: The same rule as a JSON Schema pattern (ECMA-262 escapes, read alike by Python's re).
STRING_PATTERN = r"^[^\u0000\ud800-\udfff]*$"

_SKIP = frozenset({"default", "metadata", "serialization", "expected", "ref", "schema_ref"})


def _storable(value: Any) -> Any:
    if isinstance(value, str) and _FORBIDDEN.search(value):
        raise PydanticCustomError("string_characters",
                                  "must not contain NUL (U+0000) or unpaired surrogates")
    return value


def _integral(value: Any) -> Any:
    return int(value) if type(value) is float and value.is_integer() else value


def _harden(node: Any) -> None:
    """Make the number schemas strict and finite and bound strings and collections, in place,
    everywhere under ``node`` (a pydantic-core schema)."""
    if isinstance(node, list):
        for item in node:
            _harden(item)
        return
    if not isinstance(node, dict):
        return
    for key, value in node.items():
        if key not in _SKIP:
            _harden(value)
    kind = node.get("type")
    if kind in ("int", "float", "bool"):
        node["strict"] = True
    if kind == "float":
        node["allow_inf_nan"] = False
    if kind == "int" and not node.get("metadata", {}).get("demisurv_hardened"):
        inner = dict(node, metadata={**node.get("metadata", {}), "demisurv_hardened": True})
        node.clear()
        node.update(core_schema.no_info_before_validator_function(_integral, inner))
    if kind in ("list", "dict", "set", "frozenset"):
        node.setdefault("max_length", MAX_ITEMS)
    if kind == "dict" and node.get("keys_schema", {}).get("type") == "function-before":
        # a key pattern would turn the mapping into patternProperties in the JSON Schema
        node["keys_schema"]["schema"].pop("pattern", None)
    if kind == "str" and not node.get("metadata", {}).get("demisurv_hardened"):
        node.setdefault("max_length", MAX_STRING_LENGTH)
        node.setdefault("pattern", STRING_PATTERN)
        # checked before the pattern, for a message that says what is wrong
        inner = dict(node, metadata={**node.get("metadata", {}), "demisurv_hardened": True})
        node.clear()
        node.update(core_schema.no_info_before_validator_function(_storable, inner))


class InputModel(BaseModel):
    """A request model: strict, finite, bounded (see the module's docstring)."""

    model_config = ConfigDict(extra="forbid", regex_engine="python-re")

    @classmethod
    def __get_pydantic_core_schema__(cls, source: Any, handler: GetCoreSchemaHandler
                                     ) -> core_schema.CoreSchema:
        schema = handler(source)
        _harden(schema)
        return schema

#: Free text (where a value comes from, a note): longer than a name.
MAX_TEXT_LENGTH = 2000
Text = Annotated[str, Field(max_length=MAX_TEXT_LENGTH)]
