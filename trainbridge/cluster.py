"""Connecting to a Dask distributed cluster, for the sweep and the diagnosis
(``--scheduler tcp://host:8786``; ``pip install 'trainbridge[cluster]'``)."""
from __future__ import annotations

from .errors import InputError


def dask_client(scheduler: str, timeout_s: float = 30.0):
    """A ``distributed.Client`` connected to ``scheduler`` (``tcp://host:8786``) within
    ``timeout_s`` [s], or one clear error (dask missing, scheduler not reachable)."""
    try:
        from distributed import Client
    except ImportError as err:   # pragma: no cover - an optional dependency
        raise InputError("--scheduler", "dask", f"needs dask[distributed] ({err})") from None
    try:
        return Client(scheduler, timeout=f"{timeout_s}s")
    except (OSError, TimeoutError) as err:
        raise InputError("--scheduler", scheduler, f"no Dask scheduler reachable there ({type(err).__name__}: {err})") from None
