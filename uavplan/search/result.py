"""The plain-data result every search returns."""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass, field
from typing import Any

Node = Hashable
#: reason code of a search whose goal cannot be reached from its start
UNREACHABLE = "unreachable"


@dataclass(frozen=True)
class SearchResult:
    """What a search found and how it explored.

    Attributes
    ----------
    path : list
        Nodes from start to goal inclusive; empty when no route was found.
    cost : float
        Sum of the edge weights along ``path`` (grid steps count 1, diagonals sqrt 2,
        in cells); ``inf`` when no route was found. For Grassfire it is the number of
        steps.
    found : bool
        Whether a route was found.
    expanded : list
        Nodes in the order they were taken off the open list (the thesis's *visited*
        cells, Fig. 35 and 37).
    queued : list
        Nodes in the order they were first put on the open list (the thesis's
        *explored* cells).
    distance : numpy.ndarray or dict
        g-values (Dijkstra, A*) or the wave values (Grassfire); for grid graphs an array
        of the grid's shape with ``inf`` where unreached, otherwise a dict node -> value.
    reason : str or None
        Why no route was found, as a code: ``"unreachable"`` (the goal cannot be reached from
        the start); ``None`` when one was.
    message : str or None
        The same for a person, naming the start and the goal.
    algorithm : str
        Name of the search that produced the result.
    extra : dict
        Anything else a search reports (``n_expanded`` when no trace was kept).
    """

    path: list
    cost: float
    found: bool
    expanded: list
    queued: list
    distance: Any
    reason: str | None = None
    message: str | None = None
    algorithm: str = ""
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.found != bool(self.path):
            raise ValueError("SearchResult: found must be True exactly when path is not empty")

    @property
    def n_expanded(self) -> int:
        """Number of expansions (a node taken off the open list twice counts twice).

        A compiled kernel run without a trace leaves ``expanded`` empty and puts the
        count in ``extra["n_expanded"]``.
        """
        return int(self.extra.get("n_expanded", len(self.expanded)))
