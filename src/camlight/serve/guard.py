"""Who may talk to `camlight serve`: the Host, Origin and request-kind checks run before any
route (docs/serve.md, "Security and privacy").

A web page on any domain can re-point its name to 127.0.0.1 (DNS rebinding): the browser then
sends ``Host: thatname:PORT`` and ``Origin: http://thatname:PORT``, so an Origin that equals the
request's own Host proves nothing. Here both are compared with a fixed list instead:

- Host: the bound address, ``localhost``, ``127.0.0.1``, ``[::1]`` and the names given with
  ``camlight serve --allow-host``, each with the port the request came in on; on a wildcard
  address (0.0.0.0, ::) also any IP literal (a rebinding page has a DNS name, so a literal
  Host can only come from a page the server itself served, or from no page at all).
- Origin (when a request carries one): a page on one of those hosts and ports, or one of the
  origins given with ``camlight serve --allow-origin``; ``null`` and everything else is
  refused.
- State changes (POST, and settings messages on the WebSocket) need an allowed Origin, not
  only no foreign one, and POST needs ``Content-Type: application/json``: a form or a
  ``text/plain`` POST, which any page may send without a CORS preflight, is refused.

The checks are Jupyter's (its server's ``allow_remote_access`` / ``local_hostnames`` and
``allow_origin``); Starlette's ``TrustedHostMiddleware`` checks the Host alone.
"""

from __future__ import annotations

import ipaddress
from dataclasses import dataclass

__all__ = ["LOOPBACK_NAMES", "RequestPolicy", "normalize_host_name", "normalize_origin",
           "split_host"]

#: the names every server answers to (with its port)
LOOPBACK_NAMES = ("localhost", "127.0.0.1", "[::1]")
_DEFAULT_PORTS = {"http": 80, "https": 443, "ws": 80, "wss": 443}
_WILDCARDS = ("", "0.0.0.0", "::", "[::]")


def normalize_host_name(name: str) -> str:
    """A host name as Host headers spell it: lower case, an IPv6 literal in brackets.

    Parameters
    ----------
    name : a DNS name, an IPv4 literal, or an IPv6 literal with or without brackets.

    Returns
    -------
    str : e.g. "localhost", "127.0.0.1", "[::1]".

    Raises
    ------
    ValueError
        For an empty name, or one holding a scheme, a path, a port or a space.

    Examples
    --------
    >>> normalize_host_name("::1"), normalize_host_name("Studio.Local")
    ('[::1]', 'studio.local')
    """
    text = str(name).strip().lower()
    if text.startswith("[") and text.endswith("]"):
        text = text[1:-1]
    try:
        address = ipaddress.ip_address(text)
    except ValueError:
        if not text or any(c in text for c in "/:@ []?#\\") or text.startswith("."):
            raise ValueError(f"{name!r}: expected a host name or an IP address (no scheme, "
                             "port or path)") from None
        return text
    return f"[{address.compressed}]" if address.version == 6 else address.compressed


def split_host(value: str) -> tuple[str, int | None] | None:
    """A Host header's (name, port): name normalized (`normalize_host_name`), port None when
    the header gives none; None for a header that is no host[:port].

    Parameters
    ----------
    value : the header, e.g. "localhost:8765" or "[::1]:8765".

    Returns
    -------
    (str, int or None) or None

    Examples
    --------
    >>> split_host("[::1]:8765"), split_host("LOCALHOST"), split_host("a:b")
    (('[::1]', 8765), ('localhost', None), None)
    """
    text = value.strip()
    port = None
    if text.startswith("["):
        end = text.find("]")
        if end < 0:
            return None
        name, rest = text[:end + 1], text[end + 1:]
        if rest:
            if not rest.startswith(":"):
                return None
            port = rest[1:]
    else:
        name, sep, port_text = text.rpartition(":")
        if not sep:
            name, port_text = text, None
        port = port_text
    if port is not None:
        if not port.isdigit() or len(port) > 5 or not 0 < int(port) <= 65535:
            return None
        port = int(port)
    try:
        return normalize_host_name(name), port
    except ValueError:
        return None


def normalize_origin(origin: str) -> str:
    """An origin as browsers send it: "scheme://host[:port]", lower case, no trailing slash
    and no default port.

    Parameters
    ----------
    origin : e.g. "https://Studio.Example:443/".

    Returns
    -------
    str : e.g. "https://studio.example".

    Raises
    ------
    ValueError
        For anything that is not an http(s) origin (a path, no scheme, "null").

    Examples
    --------
    >>> normalize_origin("https://Studio.Example:443/")
    'https://studio.example'
    """
    parsed = _split_origin(origin)
    if parsed is None:
        raise ValueError(f"{origin!r}: expected an origin, scheme://host[:port] (http or "
                         "https)")
    scheme, name, port = parsed
    return f"{scheme}://{name}" + ("" if port == _DEFAULT_PORTS[scheme] else f":{port}")


def _split_origin(origin: str) -> tuple[str, str, int] | None:
    scheme, sep, rest = origin.strip().partition("://")
    scheme = scheme.lower()
    if not sep or scheme not in ("http", "https"):
        return None
    rest = rest.removesuffix("/")
    if "/" in rest or "@" in rest or "?" in rest or "#" in rest:
        return None
    host = split_host(rest)
    if host is None:
        return None
    name, port = host
    return scheme, name, _DEFAULT_PORTS[scheme] if port is None else port


@dataclass(frozen=True)
class RequestPolicy:
    """The hosts and origins a server answers.

    Parameters
    ----------
    bound_host : the address the server listens on (its --host).
    allowed_hosts : more names the Host header may hold: NAME (with the server's port) or
        NAME:PORT (with that port only: the server behind a forwarded port).
    allowed_origins : more page origins allowed (scheme://host[:port], exactly).

    Attributes
    ----------
    hosts : frozenset of normalized names (the bound address, the loopback names, the added
        ones), valid with the port a request came in on.
    origins : frozenset of the added origins, normalized.
    any_ip : True on a wildcard address: any IP literal is a valid Host too.
    host_ports : frozenset of (name, port) added with their own port.
    """

    hosts: frozenset
    origins: frozenset
    any_ip: bool
    host_ports: frozenset = frozenset()

    @classmethod
    def make(cls, bound_host: str = "127.0.0.1", allowed_hosts=(), allowed_origins=()
             ) -> RequestPolicy:
        """The policy of a server bound to `bound_host`.

        Parameters
        ----------
        bound_host : the address the server listens on.
        allowed_hosts : more Host names, NAME or NAME:PORT (`split_host` each).
        allowed_origins : more origins (`normalize_origin` each).

        Returns
        -------
        RequestPolicy

        Raises
        ------
        ValueError
            For a name or an origin that is none.
        """
        any_ip = bound_host.strip().lower() in _WILDCARDS
        hosts = set(LOOPBACK_NAMES)
        host_ports = set()
        for given in allowed_hosts:
            parsed = split_host(given) if given and "/" not in given else None
            if parsed is None:
                raise ValueError(f"{given!r}: expected a host name or an IP address, with a "
                                 "port or without (no scheme or path)")
            name, port = parsed
            if port is None:
                hosts.add(name)
            else:
                host_ports.add((name, port))
        if not any_ip:
            hosts.add(normalize_host_name(bound_host))
        return cls(frozenset(hosts), frozenset(normalize_origin(o) for o in allowed_origins),
                   any_ip, frozenset(host_ports))

    def host_ok(self, name: str, port: int | None, server_port: int | None) -> bool:
        """Whether a (name, port) may be this server's: a listed name (or, on a wildcard
        address, an IP literal) with the port the request came in on.

        Parameters
        ----------
        name : the normalized host name.
        port : the port it names (None: the scheme's default, 80).
        server_port : the port the request came in on (None: not known, not checked).

        Returns
        -------
        bool
        """
        if (name, 80 if port is None else port) in self.host_ports:
            return True
        if server_port is not None and (80 if port is None else port) != server_port:
            return False
        if name in self.hosts:
            return True
        if self.any_ip:
            try:
                ipaddress.ip_address(name.strip("[]"))
            except ValueError:
                return False
            return True
        return False

    def host_header_ok(self, value: str | None, server_port: int | None) -> bool:
        """Whether a request's Host header names this server (`host_ok`).

        Parameters
        ----------
        value : the Host header (None: absent, refused).
        server_port : the port the request came in on.

        Returns
        -------
        bool
        """
        parsed = split_host(value) if value else None
        return parsed is not None and self.host_ok(*parsed, server_port)

    def origin_ok(self, origin: str, server_port: int | None) -> bool:
        """Whether a page of `origin` may use this server: one of the added origins, or a
        page served from an allowed host on this port. Never compared with the request's own
        Host (a rebinding page sets both).

        Parameters
        ----------
        origin : the Origin header.
        server_port : the port the request came in on.

        Returns
        -------
        bool
        """
        parsed = _split_origin(origin)
        if parsed is None:
            return False
        scheme, name, port = parsed
        if normalize_origin(origin) in self.origins:
            return True
        return self.host_ok(name, port, server_port)

    def cors_origin(self, origin: str) -> bool:
        """Whether `origin` is an added origin (the pages that get CORS headers).

        Parameters
        ----------
        origin : the Origin header.

        Returns
        -------
        bool
        """
        try:
            return normalize_origin(origin) in self.origins
        except ValueError:
            return False

    def refusal(self, scope) -> str | None:
        """Why a request or WebSocket handshake is refused (one line), or None when it may
        go on: its Host, its Origin, and for a state change (a method other than GET, HEAD
        or OPTIONS) an allowed Origin and a JSON content type.

        Parameters
        ----------
        scope : the ASGI scope ("http" or "websocket").

        Returns
        -------
        str or None
        """
        headers = _headers(scope)
        server = scope.get("server")
        server_port = server[1] if server else None
        host = headers.get("host")
        if not self.host_header_ok(host, server_port):
            return (f"host {host!r} not allowed: this server answers "
                    f"{', '.join(sorted(self.hosts))} on its port "
                    "(camlight serve --allow-host NAME adds a name)")
        origin = headers.get("origin")
        if origin is not None and not self.origin_ok(origin, server_port):
            return (f"origin {origin!r} not allowed (camlight serve --allow-origin ORIGIN "
                    "adds a page's origin)")
        if scope["type"] == "http" and scope.get("method", "GET") not in ("GET", "HEAD",
                                                                          "OPTIONS"):
            if origin is None:
                return (f"{scope.get('method')} needs an Origin header naming an allowed "
                        "page")
            kind = headers.get("content-type", "").split(";")[0].strip().lower()
            if kind != "application/json":
                return (f"{scope.get('method')} needs Content-Type: application/json (a "
                        "form or text/plain request is refused)")
        return None


def _headers(scope) -> dict[str, str]:
    """The scope's headers by lower-case name (a repeated header: its first value)."""
    out: dict[str, str] = {}
    for key, value in scope.get("headers", []):
        out.setdefault(key.decode("latin-1").lower(), value.decode("latin-1"))
    return out
