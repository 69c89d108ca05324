"""Neighbour searches behind one :class:`NeighbourSearch` contract."""

from riverice.neighbours.base import NEIGHBOUR_SEARCHES, NeighbourSearch, Pairs

get = NEIGHBOUR_SEARCHES.get
available = NEIGHBOUR_SEARCHES.available

__all__ = ["NEIGHBOUR_SEARCHES", "NeighbourSearch", "Pairs", "available", "get"]
