"""What every command reads and prints: one JSON object in, one JSON object out, and bad input
as ``<field path>: <rule>`` lines on stderr (exit status 2), the gateway's 422 text."""

from __future__ import annotations

import json
import sys
from typing import Any

from pydantic import BaseModel, ValidationError

from services.platform.errors import format_error, pydantic_errors

EXIT_BAD_INPUT = 2


class BadInput(Exception):
    def __init__(self, lines: list[str]):
        self.lines = lines


def read_text(path: str | None) -> str:
    """A file's text, or stdin's for no path or ``-``."""
    return sys.stdin.read() if path in (None, "-") else open(path).read()


def parse_json(text: str, where: str = "(root)") -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise BadInput([f"{where}: invalid JSON: {exc}"]) from None


def read_json(path: str | None) -> Any:
    return parse_json(read_text(path))


def validate(model: type[BaseModel], data: Any) -> BaseModel:
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise bad_input(exc) from None


def bad_input(exc: ValidationError) -> BadInput:
    return BadInput([format_error(loc, msg) for loc, msg in pydantic_errors(exc)])


def emit(obj: Any) -> None:
    json.dump(obj, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")
