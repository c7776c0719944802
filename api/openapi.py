"""The OpenAPI document of the gateway: ``python -m api.openapi [--out FILE]`` (``make
openapi`` writes openapi/openapi.json, which a test compares with the app)."""

from __future__ import annotations

import argparse
import json
import sys

from api.main import create_app
from services.platform.settings import Settings


def openapi_text() -> str:
    return json.dumps(create_app(Settings()).openapi(), indent=2, sort_keys=True) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m api.openapi", description=__doc__)
    parser.add_argument("--out", help="write here (default: stdout)")
    args = parser.parse_args(argv)
    text = openapi_text()
    if args.out:
        with open(args.out, "w") as handle:
            handle.write(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
