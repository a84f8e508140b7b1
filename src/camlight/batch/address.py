"""A Dask scheduler's address, checked before any connection (re-exported by engine.py)."""

from __future__ import annotations

import ipaddress

from ..errors import UsageError

__all__ = ["check_scheduler_address"]


#: the protocols a scheduler address may name
_SCHEDULER_PROTOCOLS = ("tcp", "tls", "ws", "wss")


def _port_ok(port: str) -> bool:
    """Whether a scheduler address's `port` is 1..65535, in at most five digits."""
    return port.isdigit() and len(port) <= 5 and 0 < int(port) <= 65535


def _host_ok(host: str) -> bool:
    """Whether a scheduler address's `host` is an IPv6 literal in brackets or, with no
    bracket or colon, a name or IPv4 address (no ``/@?#``, no space, not starting with a dot)."""
    if host.startswith("[") or host.endswith("]") or ":" in host:
        if not (host.startswith("[") and host.endswith("]")):
            return False
        try:
            return ipaddress.ip_address(host[1:-1]).version == 6
        except ValueError:
            return False
    return not any(c in host for c in "/@?# ") and not host.startswith(".")


def check_scheduler_address(scheduler: str) -> str:
    """A scheduler address as Dask takes it ("tcp://HOST:PORT"; "HOST:PORT" gets tcp://),
    checked: a known protocol, a host (an IPv6 literal in brackets) and a port 1..65535.

    Parameters
    ----------
    scheduler : the address given.

    Returns
    -------
    str : the address with its protocol.

    Raises
    ------
    UsageError
        For anything else (``tcp://[::1``, ``tcp://127.0.0.1:99999``, ``nonsense:x``).

    Examples
    --------
    >>> check_scheduler_address("127.0.0.1:8786"), check_scheduler_address("tcp://[::1]:8786")
    ('tcp://127.0.0.1:8786', 'tcp://[::1]:8786')
    """
    text = scheduler.strip()
    if "://" not in text:
        text = f"tcp://{text}"
    proto, _, hostport = text.partition("://")
    host, _, port = hostport.rpartition(":")
    if proto not in _SCHEDULER_PROTOCOLS or not host or not _port_ok(port) \
            or not _host_ok(host):
        raise UsageError(f"expects tcp://HOST:PORT (PORT 1..65535, an IPv6 host in brackets), "
                         f"got {scheduler!r}", param="scheduler")
    return f"{proto}://{host}:{int(port)}"
