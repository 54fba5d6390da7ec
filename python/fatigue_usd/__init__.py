"""fatigue-usd: biosignals to USD layers that make a character breathe, flush and sweat.

The work is done in Rust (``fatigue_usd._native``); this package is the thin shim that
registers the ``FatigueAPI`` schema with whatever ``pxr`` is importable (usd-core by
default, or a DCC's own USD) and gives the command line and the pipeline API.

Example::

    import fatigue_usd
    fatigue_usd.run(["demo", "--out", "shot"])   # same as `fatigue-usd demo --out shot`
"""

from __future__ import annotations

import os as _os

from . import _native

__version__: str = _native.version()

SCHEMA_DIR: str = _os.path.join(_os.path.dirname(_os.path.abspath(__file__)), "schemas", "FatigueAPI")


def register_schema() -> bool:
    """Register the codeless FatigueAPI schema with pxr's plugin registry.

    Returns True when the schema is available afterwards. Safe to call more than once;
    a no-op when pxr cannot be imported (layers that use the schema open without it).
    """
    try:
        from pxr import Plug
    except ImportError:
        return False
    registry = Plug.Registry()
    if registry.GetPluginWithName("fatigueUsd") is None and _os.path.isfile(
        _os.path.join(SCHEMA_DIR, "plugInfo.json")
    ):
        registry.RegisterPlugins(_os.path.realpath(SCHEMA_DIR))
    return registry.GetPluginWithName("fatigueUsd") is not None


def run(argv: list[str]) -> int:
    """Run a ``fatigue-usd`` command (``argv`` without the program name); returns its exit code.

    >>> import fatigue_usd
    >>> fatigue_usd.run(["--version"])  # doctest: +SKIP
    0
    """
    return _native.main(["fatigue-usd", *argv])


register_schema()

__all__ = ["run", "register_schema", "SCHEMA_DIR", "__version__"]
