"""The periodic-steady-state test of a run integrated cycle by cycle.

One test for every brute-force run (the nodal ``simulate`` and the reference run of
:mod:`freepiston.limit_cycle.brute_force`): fed the signed, dimensionless change
``D_k`` of the run's steady metrics over each cycle, it estimates the drift that
remains and says when the run is steady.

With ``d_k = max |D_k|``, a run approaching its periodic state along its slowest
mode changes by ``d_k = q r^k``: the rest of the approach is ``d_k / (1 - r)``.
The ratio ``r`` is measured over windows, ``(sum of the last w d / sum of the w
before)^(1/w)`` (``w`` up to ``WINDOW``), so that a one-cycle ripple (a jump of the
slow-mode extrapolation re-settling, the noise of a loose integration tolerance)
does not read as a fast decay or a stall; it is capped at ``max_ratio``.

The floor of the changes is the integration noise (a loose ``rtol``): there they
stop decaying (``r`` near one) and the geometric estimate would take the noise for
the slowest possible approach, ``d_k / (1 - max_ratio)``, and never stop. Noise has
no direction: over the last ``2 WINDOW`` cycles its net change ``|sum D|`` is a
fraction of its gross ``sum d``, while a slow approach keeps its direction (net =
gross). So where the changes do not decay (``r > NOISE_RATIO``) and the net is less
than half the gross, they are noise, which does not add up to a drift: the estimate
is what did add up, the larger of ``d_k`` and the net change over those cycles. (A
slowly rotating approach, a complex multiplier, also has a small net change over a
turn, but it decays: ``r`` below ``NOISE_RATIO`` keeps it geometric.) After a jump
of the state (the slow-mode extrapolation) the history restarts, and the jump's ratio
is the least ``r`` used until the next one: what the jump left of the slow mode
decays with it, hidden under the fast modes re-settling. The run is steady when the
estimate is below the tolerance for ``CONFIRM`` cycles in a row (docs/nodal.md,
section 5).
"""

from __future__ import annotations

import numpy as np

WINDOW = 4  # cycles per window of the decay-ratio estimate
DIRECTIONLESS = 0.5  # net over gross change below this: no drift, noise
NOISE_RATIO = 0.95  # windowed decay ratio above which changes are not decaying
CONFIRM = 3  # consecutive cycles below the tolerance


class SteadyTest:
    """Remaining-drift estimate and steady decision from the per-cycle changes.

    ``tolerance``: the largest remaining drift of a steady run; ``max_ratio``: the
    cap of the decay ratio (the slowest approach the estimate trusts);
    ``min_changes``: changes needed before any decision; ``noise``: take changes with
    neither decay nor direction for noise (False: a reference run, which stops on a
    decay only, however long the noise floor makes it)."""

    def __init__(self, tolerance: float, max_ratio: float = 0.99, min_changes: int = CONFIRM,
                 noise: bool = True):
        self.tolerance, self.max_ratio, self.noise = tolerance, max_ratio, noise
        self.min_changes = max(min_changes, CONFIRM)
        self.changes: list[np.ndarray] = []
        self.estimates: list[float] = []
        self.min_ratio = 0.0

    def reset(self, min_ratio: float = 0.0) -> None:
        """Forget the history (after a jump of the state: its changes are no free decay).

        ``min_ratio``: the decay ratio of a mode known to remain (the slow mode a jump
        removed to within its ratio's error); the estimate uses no faster decay, so that
        the other modes re-settling fast after the jump do not hide what remains of it."""
        self.changes.clear()
        self.estimates.clear()
        self.min_ratio = min(min_ratio, self.max_ratio)

    @property
    def drift(self) -> float:
        """The last remaining-drift estimate (inf before the second change)."""
        return self.estimates[-1] if self.estimates else float("inf")

    def add(self, change: np.ndarray) -> bool:
        """Record the change over one more cycle; True if the run is now steady."""
        change = np.asarray(change, dtype=float)
        self.changes.append(change)
        if len(self.changes) >= 2:
            self.estimates.append(self._estimate())
        return (len(self.changes) >= self.min_changes and len(self.estimates) >= CONFIRM
                and max(self.estimates[-CONFIRM:]) < self.tolerance)

    def _estimate(self) -> float:
        d = np.array([np.max(np.abs(c)) if c.size else 0.0 for c in self.changes])
        last = float(d[-1])
        w = min(WINDOW, len(d) // 2)
        previous = float(d[-2 * w:-w].sum())
        r = (float(d[-w:].sum()) / previous) ** (1.0 / w) if previous > 0.0 else 0.0
        if self.noise and len(d) >= 2 * WINDOW and r > NOISE_RATIO:
            net = float(np.max(np.abs(np.sum(self.changes[-2 * WINDOW:], axis=0))))
            if net < DIRECTIONLESS * float(d[-2 * WINDOW:].sum()):
                return max(last, net)  # not decaying, no direction: noise
        return last / (1.0 - min(max(r, self.min_ratio), self.max_ratio))
