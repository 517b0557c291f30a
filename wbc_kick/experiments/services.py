"""Fail-fast checks of the outside services a sweep or a tuning run talks to: an Optuna storage
URL and a Dask scheduler address. Each check takes at most a few seconds and raises
:class:`~wbc_kick.errors.ConfigError` naming the URL and what is allowed, before any kick runs.
"""

from __future__ import annotations

import socket
from urllib.parse import urlsplit

from wbc_kick.errors import ConfigError

#: Seconds a TCP connection to a service may take before it counts as unreachable.
CONNECT_TIMEOUT_S = 3.0
#: Default ports of the database servers Optuna's RDB storage speaks to.
_DB_PORTS = {"postgresql": 5432, "mysql": 3306, "mariadb": 3306, "mssql": 1433, "oracle": 1521}
DASK_DEFAULT_PORT = 8786
_DASK_SCHEMES = ("tcp", "tls")


def _reachable(host: str, port: int, timeout: float) -> str | None:
    """None if a TCP connection to host:port opens within ``timeout``; else why not."""
    try:
        with socket.create_connection((host, port), timeout=timeout):
            return None
    except OSError as exc:
        return exc.strerror or type(exc).__name__


def check_storage_url(url: str, timeout: float = CONNECT_TIMEOUT_S) -> None:
    """An Optuna storage URL that parses, names a database kind SQLAlchemy knows, and whose server
    (for a networked database) accepts a connection."""
    from sqlalchemy.engine import make_url
    from sqlalchemy.exc import ArgumentError, NoSuchModuleError

    example = "e.g. sqlite:///out/tune.db or postgresql://user:password@host:5432/db"
    try:
        parsed = make_url(url)
    except (ArgumentError, ValueError):
        raise ConfigError(f"cannot parse the storage URL {url!r}; expected a database URL, {example}") from None
    try:
        parsed.get_dialect()
    except NoSuchModuleError:
        raise ConfigError(f"unknown database kind {parsed.drivername!r} in the storage URL {url!r}; "
                          f"{example}") from None
    backend = parsed.get_backend_name()
    if backend == "sqlite" or parsed.host is None:
        return
    port = parsed.port or _DB_PORTS.get(backend)
    if port is None:
        return
    why = _reachable(parsed.host, port, timeout)
    if why is not None:
        shown = parsed.render_as_string(hide_password=True)
        raise ConfigError(f"cannot reach the storage database at {shown!r} ({parsed.host}:{port}: {why} "
                          f"within {timeout:g} s); start the database or give another --storage URL")


def check_scheduler_address(address: str | None, timeout: float = CONNECT_TIMEOUT_S) -> str:
    """A Dask scheduler address (``tcp://host:port``, ``tls://host:port`` or ``host:port``) that
    accepts a connection, or an in-process ``inproc://`` one; returns it with its scheme."""
    if not address:
        raise ConfigError("the dask backend needs --scheduler ADDRESS (e.g. tcp://127.0.0.1:8786)")
    full = address if "://" in address else f"tcp://{address}"
    if full.startswith("inproc://"):  # a cluster inside this process (distributed.LocalCluster(processes=False))
        return full
    try:
        parts = urlsplit(full)
        host, port = parts.hostname, parts.port or DASK_DEFAULT_PORT
    except ValueError:
        host = None
    else:
        if parts.scheme not in _DASK_SCHEMES or parts.path not in ("", "/"):
            host = None
    if not host:
        raise ConfigError(f"malformed Dask scheduler address {address!r}; expected tcp://HOST:PORT "
                          f"(e.g. tcp://127.0.0.1:8786)")
    why = _reachable(host, port, timeout)
    if why is not None:
        raise ConfigError(f"cannot reach the Dask scheduler at {address!r} ({host}:{port}: {why} within "
                          f"{timeout:g} s); start it with `dask scheduler` or give another --scheduler")
    return full
