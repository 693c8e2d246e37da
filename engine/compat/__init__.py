"""ESyS-Particle 2.3.5 compatibility: run unchanged ESyS Python scripts on the dembatch engine.

``engine.compat.script.run_script`` installs modules named ``esys``, ``esys.lsm``,
``esys.lsm.util`` and ``esys.lsm.geometry`` for the duration of the run (no package named
``esys`` is installed). An ESyS call that dembatch does not support raises ``UnsupportedEsysCall``
naming it; nothing is silently ignored.
"""


class UnsupportedEsysCall(Exception):
    """An ESyS-Particle API name that dembatch does not implement (yet)."""


def unsupported(name: str, hint: str = "") -> UnsupportedEsysCall:
    msg = f"{name} is not supported by dembatch"
    return UnsupportedEsysCall(msg + (f" ({hint})" if hint else ""))
