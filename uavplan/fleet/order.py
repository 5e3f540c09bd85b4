"""Other planning orders, tried when the given order leaves some drones without a route.

With routes as obstacles, the order matters: an early long route can close the way of a
later drone. The search is bounded: first each failed drone moved to the front, then all
failed drones first, then random orders from a seeded generator, at most ``limit`` in all.
An order is better when it plans more drones, then when its total length is shorter.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np


def candidate_orders(base: Sequence, failed: Sequence, limit: int, rng: np.random.Generator) -> Iterator[tuple]:
    """Up to ``limit`` orders different from ``base`` (each at most once).

    >>> list(candidate_orders((1, 2, 3), [3], 2, np.random.default_rng(0)))
    [(3, 1, 2), (3, 2, 1)]
    """
    base = tuple(base)
    seen = {base}
    count = 0

    def fresh(order: tuple) -> bool:
        if order in seen:
            return False
        seen.add(order)
        return True

    guided = [(f, *[k for k in base if k != f]) for f in failed]
    guided.append((*failed, *[k for k in base if k not in failed]))
    for order in guided:
        if count >= limit:
            return
        if fresh(order):
            count += 1
            yield order
    attempts = 0
    while count < limit and attempts < 20 * limit:
        attempts += 1
        order = tuple(base[i] for i in rng.permutation(len(base)))
        if fresh(order):
            count += 1
            yield order


def score(results: dict) -> tuple[int, float]:
    """Planned drones (more is better), then minus the total length (shorter is better)."""
    plans = [r for r in results.values() if r.ok]
    return len(plans), -round(sum(p.length_m for p in plans), 9)
