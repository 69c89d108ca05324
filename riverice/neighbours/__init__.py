"""Neighbour searches behind one :class:`NeighbourSearch` contract.

Methods (registry names): ``brute-force`` (the reference), ``heapsort`` (the
sorted list of §3.5), ``linked-list`` (Hockney & Eastwood cells), ``quadtree``
and ``kdtree`` (an adapter over ``scipy.spatial.cKDTree``).
"""

from riverice.neighbours import brute_force, heapsort, kdtree, linked_list, quadtree  # noqa: F401
from riverice.neighbours.base import (
    NEIGHBOUR_SEARCHES,
    WINDOWS,
    NeighbourSearch,
    Pairs,
    SearchInput,
    empty_pairs,
    validate_search_input,
)
from riverice.neighbours.workload import jittered_lattice

get = NEIGHBOUR_SEARCHES.get
available = NEIGHBOUR_SEARCHES.available

__all__ = [
    "NEIGHBOUR_SEARCHES",
    "WINDOWS",
    "NeighbourSearch",
    "Pairs",
    "SearchInput",
    "available",
    "empty_pairs",
    "get",
    "jittered_lattice",
    "validate_search_input",
]
