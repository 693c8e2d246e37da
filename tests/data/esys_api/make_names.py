"""Record the public names of ESyS-Particle 2.3.5's Python API into names.json.

Run with Debian's own interpreter (where the esys-particle package lives), not the venv's:

    /usr/bin/python3 tests/data/esys_api/make_names.py > tests/data/esys_api/names.json

For every public name of esys.lsm, esys.lsm.util and esys.lsm.geometry it records its kind
(class, function, module, other); for the classes LsmMpi, NRotSphere and RotSphere every public
method. For each callable it also records the C++ signatures that Boost.Python reports when it
is called with an argument it cannot convert (Boost.Python lists every overload with its
argument names), which is where dembatch takes ESyS's positional order and keyword names from.
No simulation is started (nothing here needs MPI).
"""
import json
import re
import sys

import esys.lsm as lsm
import esys.lsm.geometry as geometry
import esys.lsm.util as util


class _Unconvertible(object):
    pass


def kind(obj):
    if isinstance(obj, type(sys)):
        return "module"
    if isinstance(obj, type):
        return "class"
    if callable(obj):
        return "function"
    return "other"


def signatures(fn, bound_to=None):
    """The overloads Boost.Python prints for a call it cannot match, as written ('name(type
    arg, ...)'); [] when the object is not a Boost.Python function."""
    args = (_Unconvertible(),) * 7
    try:
        if bound_to is not None:
            fn(_Unconvertible(), *args)
        else:
            fn(*args)
    except Exception as exc:  # Boost.Python.ArgumentError, or whatever the call raises
        text = str(exc)
        if "did not match C++ signature" not in text:
            return []
        lines = text.split("did not match C++ signature:", 1)[1].strip().splitlines()
        out = []
        for ln in lines:
            ln = ln.strip()
            # std::__cxx11::basic_string<...> is std::string
            ln = re.sub(r"std::__cxx11::basic_string<char, std::char_traits<char>, "
                        r"std::allocator<char> >", "std::string", ln)
            if ln:
                out.append(ln)
        return out
    return []


def public(obj):
    return sorted(n for n in dir(obj) if not n.startswith("_"))


def module_entry(mod):
    out = {}
    for n in public(mod):
        obj = getattr(mod, n)
        e = {"kind": kind(obj)}
        if e["kind"] == "class":
            e["init"] = signatures(obj)
        elif e["kind"] == "function":
            e["signatures"] = signatures(obj)
        out[n] = e
    return out


def class_entry(cls):
    base = set(dir(object)) | {"__instance_size__", "__safe_for_unpickling__",
                               "__getinitargs__", "__getstate__", "__setstate__"}
    out = {}
    for n in public(cls):
        if n in base:
            continue
        out[n] = {"kind": "method", "signatures": signatures(getattr(cls, n), bound_to=cls)}
    return out


star = {}
exec("from esys.lsm import *", star)
doc = {
    "source": "Debian esys-particle 2.3.5 (" + sys.version.split()[0] + ")",
    "esys.lsm": module_entry(lsm),
    "esys.lsm.util": module_entry(util),
    "esys.lsm.geometry": module_entry(geometry),
    "esys.lsm.LsmMpi": class_entry(lsm.LsmMpi),
    "esys.lsm.NRotSphere": class_entry(lsm.NRotSphere),
    "esys.lsm.RotSphere": class_entry(lsm.RotSphere),
    "from esys.lsm import *": sorted(n for n in star if not n.startswith("_")),
}
json.dump(doc, sys.stdout, indent=1, sort_keys=True)
sys.stdout.write("\n")
