"""Every public name of ESyS-Particle 2.3.5's Python API is implemented or listed as unsupported.

tests/data/esys_api/names.json was recorded from Debian's esys-particle 2.3.5 by make_names.py
beside it (run with Debian's /usr/bin/python3): the names of esys.lsm, esys.lsm.util,
esys.lsm.geometry, what ``from esys.lsm import *`` gives, and the methods of LsmMpi, NRotSphere
and RotSphere, with the C++ signatures Boost.Python reports (argument names included). The one
table of unsupported names, with their reasons, is engine/compat/names.py.
"""
from __future__ import annotations

import inspect
import json
import re
from pathlib import Path

import pytest

from engine.compat import UnsupportedEsysCall, is_stub
from engine.compat.names import UNSUPPORTED, display_name
from engine.compat.script import esys_modules

NAMES = json.loads((Path(__file__).parent / "data" / "esys_api" / "names.json").read_text())
MODULES = ("esys.lsm", "esys.lsm.util", "esys.lsm.geometry")
CLASSES = ("esys.lsm.LsmMpi", "esys.lsm.NRotSphere", "esys.lsm.RotSphere")
SECTIONS = MODULES + CLASSES


@pytest.fixture(scope="module")
def mods():
    return esys_modules()


def _owner(mods, section):
    if section in MODULES:
        return mods[section]
    return getattr(mods["esys.lsm"], section.rsplit(".", 1)[1])


def _lookup(mods, section, name):
    owner = _owner(mods, section)
    if section in MODULES:
        return owner.__dict__.get(name)
    return getattr(owner, name, None)


def _status(mods, section, name) -> str:
    """'implemented', 'stub' (a stand-in of the table) or 'missing'."""
    obj = _lookup(mods, section, name)
    if obj is None:
        return "missing"
    return "stub" if is_stub(obj) else "implemented"


def _util_shared(mods, name) -> bool:
    """A geometry name that is util's object (ESyS's geometry re-exports util): its status is
    util's, listed under esys.lsm.util."""
    return (name in NAMES["esys.lsm.util"]
            and mods["esys.lsm.geometry"].__dict__.get(name) is mods["esys.lsm.util"].__dict__.get(
                name))


def test_names_json_is_the_recorded_api():
    counts = {s: len(NAMES[s]) for s in SECTIONS}
    assert counts == {"esys.lsm": 79, "esys.lsm.util": 20, "esys.lsm.geometry": 61,
                      "esys.lsm.LsmMpi": 77, "esys.lsm.NRotSphere": 26, "esys.lsm.RotSphere": 26}
    assert sorted(NAMES["from esys.lsm import *"]) == sorted(NAMES["esys.lsm"])


@pytest.mark.parametrize("section", SECTIONS)
def test_every_esys_name_is_implemented_or_listed(mods, section):
    missing = []
    for name in NAMES[section]:
        qual = f"{section}.{name}"
        if section == "esys.lsm.geometry" and _util_shared(mods, name):
            qual = f"esys.lsm.util.{name}"
        status = _status(mods, section, name)
        if status == "missing" or (status == "stub" and qual not in UNSUPPORTED):
            missing.append(name)
        elif status == "implemented" or qual in UNSUPPORTED:
            continue
    assert not missing, (f"{section}: ESyS names neither implemented nor listed in "
                         f"engine/compat/names.py: {', '.join(missing)}")


def test_the_table_lists_only_real_esys_names():
    """Catches a misspelled stand-in (MeshTagPrms for MeshTagBuildPrms, ...)."""
    wrong = []
    for qual in UNSUPPORTED:
        section, name = qual.rsplit(".", 1)
        if section not in SECTIONS or name not in NAMES[section]:
            wrong.append(qual)
    assert not wrong, f"not names of ESyS 2.3.5 (see names.json): {', '.join(wrong)}"


def test_no_name_is_both_implemented_and_listed(mods):
    """When a branch implements a listed name, its table entry must go (the lead reconciles
    the geometry names at merge: this says which)."""
    both = []
    for qual in UNSUPPORTED:
        section, name = qual.rsplit(".", 1)
        if _status(mods, section, name) == "implemented":
            both.append(qual)
    assert not both, ("listed as unsupported in engine/compat/names.py but implemented: "
                      + ", ".join(both) + " — delete these entries from the table")


def _use(mods, qual):
    """Use a listed name the way a script would: call a method, instantiate or call a class or
    function, reach into a module."""
    section, name = qual.rsplit(".", 1)
    if section in CLASSES:
        cls = _owner(mods, section)
        inst = cls.__new__(cls)
        return getattr(inst, name)(1, 2)
    obj = mods[section].__dict__[name]
    try:
        obj(1, 2)
    except UnsupportedEsysCall as exc:
        first = exc
    else:
        raise AssertionError(f"{qual}: calling it did not raise")
    with pytest.raises(UnsupportedEsysCall) as e2:
        obj.someAttribute                                   # noqa: B018
    assert str(e2.value) == str(first)
    raise first


@pytest.mark.parametrize("qual", sorted(UNSUPPORTED))
def test_using_a_listed_name_raises_one_line_naming_it_and_why(mods, qual):
    with pytest.raises(UnsupportedEsysCall) as e:
        _use(mods, qual)
    msg = str(e.value)
    assert msg == f"{display_name(qual)} is not supported by dembatch: {UNSUPPORTED[qual]}"
    assert "\n" not in msg


def test_from_esys_lsm_import_star_gives_every_esys_name(mods):
    from engine.compat.script import install_esys_modules, restore_modules
    saved = install_esys_modules()
    try:
        ns: dict = {}
        exec("from esys.lsm import *", ns)
    finally:
        restore_modules(saved)
    missing = sorted(set(NAMES["from esys.lsm import *"]) - set(ns))
    assert not missing, f"from esys.lsm import * lacks {missing}"
    from engine.laws.registry import prms_classes
    plug_ins = set(prms_classes())          # laws registered by a user (tests/plugin_law.py)
    extra = sorted(set(ns) - set(NAMES["from esys.lsm import *"]) - {"__builtins__"} - plug_ins)
    assert extra == ["UnsupportedEsysCall"], f"from esys.lsm import * gives more: {extra}"


def test_esys_extension_module_aliases(mods):
    assert mods["esys.lsm.LsmPy"] is mods["esys.lsm"]
    assert mods["esys.lsm.util.FoundationPy"] is mods["esys.lsm.util"]
    assert mods["esys.lsm.geometry"].GeometryPy is mods["esys.lsm.geometry"]
    assert mods["esys.lsm.geometry"].Vec3 is mods["esys.lsm.util"].Vec3


@pytest.mark.parametrize("section", ["esys.lsm.NRotSphere", "esys.lsm.RotSphere"])
def test_particle_classes_have_exactly_esys_methods(mods, section):
    cls = _owner(mods, section)
    ours = {n for n in dir(cls) if not n.startswith("_")}
    assert ours == set(NAMES[section])


def _arg_names(sig: str) -> list[str | None]:
    """Argument names of one Boost.Python signature, after the instance (None: unnamed)."""
    inner = sig[sig.index("(") + 1:sig.rindex(")")]
    args, depth, cur = [], 0, ""
    for ch in inner:
        depth += ch == "<"
        depth -= ch == ">"
        if ch == "," and depth == 0:
            args.append(cur.strip())
            cur = ""
        else:
            cur += ch
    if cur.strip():
        args.append(cur.strip())
    out = []
    for a in args[1:]:
        a = a.split("=", 1)[0].strip()
        toks = a.replace("{lvalue}", "").split()
        name = toks[-1] if len(toks) > 1 and re.fullmatch(r"[A-Za-z_]\w*", toks[-1]) and \
            toks[-1] not in ("int", "double", "bool", "long") else None
        out.append(name)
    return out


def _overloads(section, name):
    return [_arg_names(s) for s in NAMES[section][name]["signatures"]]


@pytest.mark.parametrize("name", sorted(NAMES["esys.lsm.LsmMpi"]))
def test_lsmmpi_methods_take_esys_argument_names(mods, name):
    """Each implemented LsmMpi method accepts the arguments of every ESyS overload, by
    position and by ESyS's keyword names."""
    qual = f"esys.lsm.LsmMpi.{name}"
    if qual in UNSUPPORTED:
        pytest.skip("listed as unsupported")
    fn = getattr(_owner(mods, "esys.lsm.LsmMpi"), name)
    params = list(inspect.signature(fn).parameters.values())[1:]
    kinds = {p.kind for p in params}
    names = {p.name for p in params}
    positional = [p.name for p in params if p.kind in (p.POSITIONAL_ONLY,
                                                       p.POSITIONAL_OR_KEYWORD)]
    for args in _overloads("esys.lsm.LsmMpi", name):
        if inspect.Parameter.VAR_POSITIONAL not in kinds:
            assert len(args) <= len(positional), f"{name}: ESyS takes {len(args)} arguments"
        for a in args:
            assert a is None or a in names or inspect.Parameter.VAR_KEYWORD in kinds, \
                f"{name}: no keyword {a!r} (ESyS: {args})"
        if all(a in positional for a in args):
            assert positional[:len(args)] == args, f"{name}: positional order {positional}, " \
                                                   f"ESyS {args}"


def _module_stub_lists():
    """Each compat module's own list of stand-in names (UNSUPPORTED_NAMES), if it has one."""
    import engine.compat.geometry as geometry
    import engine.compat.lsm as lsm
    import engine.compat.util as util
    out = []
    for section, mod in (("esys.lsm", lsm), ("esys.lsm.util", util),
                         ("esys.lsm.geometry", geometry)):
        out.append(pytest.param(section, mod, id=section))
    return out


@pytest.mark.parametrize("section, mod", _module_stub_lists())
def test_compat_modules_stub_only_esys_names(section, mod):
    own = list(getattr(mod, "UNSUPPORTED_NAMES", ()))
    wrong = [n for n in own if n not in NAMES[section]]
    assert not wrong, f"{mod.__name__} stubs names ESyS does not have: {wrong}"
    for name, obj in vars(mod).items():
        if is_stub(obj):       # geometry re-exports util's names, stand-ins included
            assert obj.__esys_name__ in (f"{section}.{name}", f"esys.lsm.util.{name}")
