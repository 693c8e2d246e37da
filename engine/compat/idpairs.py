"""ESyS-Particle 2.3.5's particle-id pair containers and interaction-group handles (esys.lsm
ParticleIdPair, ParticleIdPairSet, ParticleIdPairVector, InteractionGroup, BondInteractionGroup),
as its Python API defines them:

ParticleIdPair(id1, id2)      the pair (min, max); p[0], p[1] (negative indices too), len 2,
                              ordered by (first, second), equal by value, hash first * second,
                              picklable
ParticleIdPairVector([iter])  a list of ParticleIdPair: append, clear, len, [i] (negative too),
                              [i] = pair, iteration, ==, picklable
ParticleIdPairSet([iter])     a sorted set of ParticleIdPair: union, intersection, difference
                              (new sets), len, iteration in order, ==, picklable
Elements must be ParticleIdPair objects (ESyS rejects tuples with a Boost.Python argument error,
here a one-line TypeError).

InteractionGroup / BondInteractionGroup are the handles ESyS returns from
createInteractionGroup for the groups that have one; in ESyS 2.3.5 that is only
RotThermBondPrms (every other createInteractionGroup returns None), and neither can be made from
Python ("This class cannot be instantiated from Python", RuntimeError, as in ESyS).
"""
from __future__ import annotations

import numbers


def _int(who: str, name: str, v) -> int:
    if isinstance(v, bool) or not isinstance(v, numbers.Integral):
        raise TypeError(f"{who}: {name} must be an int, got {v!r}")
    return int(v)


class ParticleIdPair:
    """ESyS ParticleIdPair(id1, id2): a pair of particle ids, stored as (min, max)."""

    __slots__ = ("_a", "_b")

    def __init__(self, id1, id2):
        a, b = _int("ParticleIdPair", "id1", id1), _int("ParticleIdPair", "id2", id2)
        self._a, self._b = min(a, b), max(a, b)

    def __len__(self) -> int:
        return 2

    def __getitem__(self, idx) -> int:
        i = _int("ParticleIdPair", "idx", idx)
        j = i + 2 if i < 0 else i
        if j == 0:
            return self._a
        if j == 1:
            return self._b
        raise IndexError(f"Index {i} out of range.")

    def __eq__(self, other):
        if not isinstance(other, ParticleIdPair):
            return NotImplemented
        return (self._a, self._b) == (other._a, other._b)

    def __lt__(self, other):
        if not isinstance(other, ParticleIdPair):
            return NotImplemented
        return (self._a, self._b) < (other._a, other._b)

    def __hash__(self) -> int:
        return self._a * self._b

    def __getinitargs__(self):
        return (self._a, self._b)

    def __reduce__(self):
        return (ParticleIdPair, (self._a, self._b))

    def __repr__(self) -> str:
        return f"ParticleIdPair({self._a}, {self._b})"


def _pair(who: str, e) -> ParticleIdPair:
    if not isinstance(e, ParticleIdPair):
        raise TypeError(f"{who}: elements must be ParticleIdPair, got {type(e).__name__} {e!r}")
    return e


class ParticleIdPairVector:
    """ESyS ParticleIdPairVector(iterable=()): a vector of ParticleIdPair."""

    def __init__(self, iterable=()):
        self._items = [_pair("ParticleIdPairVector", e) for e in iterable]

    def append(self, elem) -> None:
        self._items.append(_pair("ParticleIdPairVector.append", elem))

    def clear(self) -> None:
        self._items.clear()

    def _index(self, i) -> int:
        i = _int("ParticleIdPairVector", "index", i)
        j = i + len(self._items) if i < 0 else i
        if not 0 <= j < len(self._items):
            raise IndexError("Index out of range")
        return j

    def __getitem__(self, i) -> ParticleIdPair:
        return self._items[self._index(i)]

    def __setitem__(self, i, elem) -> None:
        self._items[self._index(i)] = _pair("ParticleIdPairVector", elem)

    def __len__(self) -> int:
        return len(self._items)

    def __iter__(self):
        return iter(list(self._items))

    def __eq__(self, other):
        if not isinstance(other, ParticleIdPairVector):
            return NotImplemented
        return self._items == other._items

    __hash__ = None

    def __getinitargs__(self):
        return (list(self._items),)

    def __reduce__(self):
        return (ParticleIdPairVector, (list(self._items),))

    def __repr__(self) -> str:
        return f"ParticleIdPairVector({self._items!r})"


class ParticleIdPairSet:
    """ESyS ParticleIdPairSet(iterable=()): a sorted set of ParticleIdPair."""

    def __init__(self, iterable=()):
        self._items = frozenset(_pair("ParticleIdPairSet", e) for e in iterable)

    @classmethod
    def _of(cls, items) -> ParticleIdPairSet:
        s = cls()
        s._items = frozenset(items)
        return s

    def _other(self, name, s) -> frozenset:
        if not isinstance(s, ParticleIdPairSet):
            raise TypeError(f"ParticleIdPairSet.{name}: set must be a ParticleIdPairSet, got "
                            f"{type(s).__name__}")
        return s._items

    def union(self, set):             # noqa: A002 -- ESyS's keyword name
        return self._of(self._items | self._other("union", set))

    def intersection(self, set):      # noqa: A002
        return self._of(self._items & self._other("intersection", set))

    def difference(self, set):        # noqa: A002
        return self._of(self._items - self._other("difference", set))

    def __len__(self) -> int:
        return len(self._items)

    def __iter__(self):
        return iter(sorted(self._items))

    def __eq__(self, other):
        if not isinstance(other, ParticleIdPairSet):
            return NotImplemented
        return self._items == other._items

    __hash__ = None

    def __getinitargs__(self):
        return (sorted(self._items),)

    def __reduce__(self):
        return (ParticleIdPairSet, (sorted(self._items),))

    def __repr__(self) -> str:
        return f"ParticleIdPairSet({sorted(self._items)!r})"


class InteractionGroup:
    """ESyS InteractionGroup: the handle of a named interaction group (getName). ESyS 2.3.5
    makes one only inside createInteractionGroup(RotThermBondPrms); not from Python."""

    def __new__(cls, *args, **kwargs):
        raise RuntimeError("This class cannot be instantiated from Python")

    def getName(self) -> str:
        return self._name


class BondInteractionGroup(InteractionGroup):
    """ESyS BondInteractionGroup (createInteraction, createInteractions, getIdPairSet): only
    RotThermBondPrms returns one in ESyS 2.3.5, and dembatch does not implement that law, so
    no script can obtain one; not from Python either."""

    def createInteraction(self, id1, id2):
        self.createInteractions([(id1, id2)])

    def createInteractions(self, idPairIterable):
        from engine.compat import unsupported
        raise unsupported("BondInteractionGroup.createInteractions",
                          "adding bonds to an existing group")

    def getIdPairSet(self) -> ParticleIdPairSet:
        g = self._lsm._engine().group(self._name)
        return ParticleIdPairSet(ParticleIdPair(int(a), int(b)) for a, b in zip(g.id1, g.id2))
