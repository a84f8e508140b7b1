"""`camlight serve`: the live lighting over HTTP and a WebSocket, and a browser studio
(docs/serve.md). Needs the optional extra: pip install 'camlight[serve]'."""

from __future__ import annotations

__all__ = ["BrowserSource", "Hub", "create_app", "require_serve"]


def require_serve() -> None:
    """Raise an ImportError with the install command when Starlette or uvicorn is missing."""
    try:
        import starlette  # noqa: F401
        import uvicorn  # noqa: F401
        import websockets  # noqa: F401
    except ImportError as exc:
        raise ImportError(f"camlight serve needs Starlette, uvicorn and websockets: "
                          f"pip install 'camlight[serve]' ({exc})") from None


def __getattr__(name):
    if name in ("Hub", "BrowserSource"):
        from . import hub  # local: lazy package attribute (hub loads sources, live, outputs)
        return getattr(hub, name)
    if name == "create_app":
        from .app import create_app  # local: lazy package attribute (as hub)
        return create_app
    raise AttributeError(name)
