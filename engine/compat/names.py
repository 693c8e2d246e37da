"""The one table of ESyS-Particle 2.3.5 names that dembatch deliberately does not provide.

Every public name of ESyS's Python API (esys.lsm, esys.lsm.util, esys.lsm.geometry, the methods
of LsmMpi, NRotSphere and RotSphere; recorded from Debian's esys-particle 2.3.5 in
tests/data/esys_api/names.json) is either implemented by the compat layer or listed here with
the reason. Keys are qualified as in names.json: ``"<section>.<name>"`` with the sections
``esys.lsm``, ``esys.lsm.util``, ``esys.lsm.geometry``, ``esys.lsm.LsmMpi``,
``esys.lsm.NRotSphere`` and ``esys.lsm.RotSphere``. Using a listed name (calling it,
instantiating it, calling it as a method, or reaching into it) raises a one-line
``UnsupportedEsysCall`` that names it and gives the reason; tests/test_esys_api_names.py checks
that the table and the implemented names cover names.json exactly.

A name of esys.lsm.geometry that esys.lsm.util also has (Vec3, BoundingBox, Quaternion, ...) is
the util object in ESyS (geometry re-exports util); it is listed under esys.lsm.util only.
"""
from __future__ import annotations

_PARTICLE_TYPE = ("a particle type dembatch does not have (it implements NRotSphere, "
                  "RotSphere and RotThermalSphere)")

UNSUPPORTED: dict[str, str] = {
    # ------------------------------------------------------------------ esys.lsm
    "esys.lsm.RotSphereVi": _PARTICLE_TYPE,
    "esys.lsm.InstallInfo": ("describes an ESyS installation (install directories, povray and "
                             "vtk); dembatch is not one"),
    "esys.lsm.Logging": "ESyS's wrapper of Python's logging module: use logging itself",

    # ------------------------------------------------------------------ esys.lsm.util
    "esys.lsm.util.InstallInfo": ("describes an ESyS installation (install directories, povray "
                                  "and vtk); dembatch is not one"),
    "esys.lsm.util.FileUtil": "ESyS's file helper for its tools: use shutil",
    "esys.lsm.util.OptParse": "ESyS's optparse extension for its tools: use argparse",
    "esys.lsm.util.PathSearcher": "ESyS's executable search helper: use shutil.which",
    "esys.lsm.util.pathSearcher": "ESyS's executable search helper: use shutil.which",
    "esys.lsm.util.Process": "ESyS's subprocess helper for its tools: use subprocess",
    "esys.lsm.util.process": "ESyS's subprocess helper for its tools: use subprocess",
    "esys.lsm.util.ThreadedWriter": "ESyS's subprocess helper for its tools: use subprocess",
    "esys.lsm.util.getLogger": "ESyS's logging helper: use logging.getLogger",
}


def display_name(qualname: str) -> str:
    """How an error names a table entry: methods as ``LsmMpi.createSphereBody``, module names in
    full (``esys.lsm.HertzianElasticPrms``)."""
    for cls in ("LsmMpi", "NRotSphere", "RotSphere"):
        prefix = f"esys.lsm.{cls}."
        if qualname.startswith(prefix):
            return cls + "." + qualname[len(prefix):]
    return qualname


def reason(qualname: str) -> str:
    return UNSUPPORTED[qualname]


def in_section(section: str) -> dict[str, str]:
    """{name: reason} of the table's entries of one section (e.g. ``"esys.lsm.LsmMpi"``)."""
    prefix = section + "."
    return {k[len(prefix):]: v for k, v in UNSUPPORTED.items()
            if k.startswith(prefix) and "." not in k[len(prefix):]}
