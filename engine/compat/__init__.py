"""ESyS-Particle 2.3.5 compatibility: run unchanged ESyS Python scripts on the dembatch engine.

``engine.compat.script.run_script`` installs modules named ``esys``, ``esys.lsm``,
``esys.lsm.util`` and ``esys.lsm.geometry`` for the duration of the run (no package named
``esys`` is installed). The ESyS names dembatch does not provide are listed, with the reason, in
the one table ``engine.compat.names.UNSUPPORTED``; using one raises a one-line
``UnsupportedEsysCall`` naming it and the reason. Nothing is silently ignored.
"""
from __future__ import annotations

from engine.compat.names import UNSUPPORTED, display_name


class UnsupportedEsysCall(Exception):
    """An ESyS-Particle API name that dembatch does not implement (yet)."""


def unsupported(name: str, hint: str = "") -> UnsupportedEsysCall:
    """The error for ``name`` (free text, e.g. "setSpatialDomain with periodic y");
    ``hint`` says why or what would work."""
    msg = f"{name} is not supported by dembatch"
    return UnsupportedEsysCall(msg + (f": {hint}" if hint else ""))


def unsupported_name(qualname: str) -> UnsupportedEsysCall:
    """The error for a name of the table (engine/compat/names.py), with its reason."""
    return unsupported(display_name(qualname), UNSUPPORTED[qualname])


class _StubMeta(type):
    """Metaclass of the stand-ins: reaching into one (``Stub.attr``) raises as calling does."""

    def __getattr__(cls, attr):
        if attr.startswith("__"):
            raise AttributeError(attr)
        raise unsupported_name(cls.__esys_name__)

    def __repr__(cls):
        return f"<dembatch stand-in for unsupported {display_name(cls.__esys_name__)}>"


def stub(qualname: str) -> type:
    """A stand-in for an unsupported ESyS class, function or module of the table: calling or
    instantiating it, or reaching into it, raises ``unsupported_name(qualname)``."""
    if qualname not in UNSUPPORTED:
        raise KeyError(f"internal: {qualname} is not in engine.compat.names.UNSUPPORTED")
    short = qualname.rsplit(".", 1)[1]

    def __new__(cls, *args, **kwargs):
        raise unsupported_name(qualname)

    return _StubMeta(short, (), {
        "__new__": __new__, "__esys_name__": qualname, "__module__": "engine.compat",
        "__doc__": f"Not supported by dembatch ({UNSUPPORTED[qualname]}): using it raises "
                   f"UnsupportedEsysCall."})


class StubMethod:
    """A method of the table (``esys.lsm.LsmMpi.<name>`` ...): calling it raises."""

    def __init__(self, qualname: str):
        if qualname not in UNSUPPORTED:
            raise KeyError(f"internal: {qualname} is not in engine.compat.names.UNSUPPORTED")
        self.__esys_name__ = qualname
        self.__doc__ = f"Not supported by dembatch: {UNSUPPORTED[qualname]}."

    def __set_name__(self, owner, name):
        self.name = name

    def __get__(self, obj, objtype=None):
        qualname = self.__esys_name__

        def method(*args, **kwargs):
            raise unsupported_name(qualname)
        method.__name__ = qualname.rsplit(".", 1)[1]
        method.__esys_name__ = qualname
        method.__doc__ = self.__doc__
        return method


def is_stub(obj) -> bool:
    """True for the stand-ins made by ``stub`` and the methods made by ``StubMethod``."""
    name = getattr(obj, "__esys_name__", None)
    return isinstance(name, str) and name in UNSUPPORTED
