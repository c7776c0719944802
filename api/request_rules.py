"""What a request must be, checked from its path and headers before a byte of its body is read.

* a path free of NUL, else 404 (no resource has such a name, and PostgreSQL cannot even
  compare one);

* JSON (``application/json`` or a ``+json`` type), else 415: every endpoint that takes a body
  reads JSON; without this FastAPI passes any other body on as bytes and the request fails
  validation with a 422 that does not say what is wrong;
* no longer than ``max_body_bytes`` by its ``Content-Length``, else 413; a body without one
  (chunked) is counted as it streams in, and refused with 413 as soon as the count passes the
  limit: the gateway never holds more than the limit of any body.
"""

from __future__ import annotations

from fastapi import HTTPException
from starlette.datastructures import Headers
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from api.problems import problem

_METHODS_WITH_BODY = frozenset({"POST", "PUT", "PATCH"})


def is_json(content_type: str) -> bool:
    media_type = content_type.split(";", 1)[0].strip().lower()
    kind, _, subtype = media_type.partition("/")
    return kind == "application" and (subtype == "json" or subtype.endswith("+json"))


def _has_body(headers: Headers) -> bool:
    return headers.get("content-length", "0") != "0" or "transfer-encoding" in headers


def _content_length(headers: Headers) -> int | None:
    try:
        return int(headers["content-length"])
    except (KeyError, ValueError):
        return None


class RequestRules:
    def __init__(self, app: ASGIApp, max_body_bytes: int) -> None:
        self.app = app
        self.max_body_bytes = max_body_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            response = self._refusal(scope["path"], Headers(scope=scope), scope["method"])
            if response is not None:
                await response(scope, receive, send)
                return
            receive = self._counted(receive)
        await self.app(scope, receive, send)

    def _counted(self, receive: Receive) -> Receive:
        received = 0

        async def counted() -> Message:
            nonlocal received
            message = await receive()
            received += len(message.get("body", b""))
            if received > self.max_body_bytes:
                # raised in the route's reading of the body: FastAPI passes an HTTPException on
                raise HTTPException(413, f"the request body is larger than {self.max_body_bytes}"
                                         " bytes (setting DEMISURV_MAX_BODY_BYTES)")
            return message

        return counted

    def _refusal(self, path: str, headers: Headers, method: str):
        if "\x00" in path:
            return problem(404, "Not found", "no resource has a NUL in its name")
        length = _content_length(headers)
        if length is not None and length > self.max_body_bytes:
            return problem(413, "Too large", f"the request body is {length} bytes, more than "
                           f"{self.max_body_bytes} (setting DEMISURV_MAX_BODY_BYTES)")
        content_type = headers.get("content-type")
        if method in _METHODS_WITH_BODY and (content_type is not None or _has_body(headers)) \
                and not is_json(content_type or ""):
            return problem(415, "Unsupported media type", "the request body must be "
                           f"application/json, not {content_type or 'untyped'}",
                           headers={"Accept-Post": "application/json"})
        return None
