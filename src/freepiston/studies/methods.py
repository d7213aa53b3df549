"""Point evaluators: one small adapter per solver, the only place that knows its API.

A sweep evaluates a *method* at each point. A method takes a :class:`PointInput`
(the engine at that point, with the source and overrides it was built from) and
the previous point's result row on the same continuation chain (``warm``, or
``None``), and returns a dict with the keys of :data:`RESULT_KEYS` (missing keys
are written empty). Every solver's result keeps the one result contract
(:mod:`freepiston.results`: the same keys, ``ok`` for a periodic state), so an adapter
reads its figures without asking which solver made them. Statuses: ``ok``,
``collision``, ``stall``, ``not_converged``...

``linearized`` wraps :mod:`freepiston.linearized`, ``nonlinear`` the nodal solver
run to its periodic steady state (brute force), ``shooting`` the limit-cycle
solver (:mod:`freepiston.limit_cycle`, shooting with continuation and Floquet
multipliers) and ``integration`` its brute-force reference on the same model.
An evaluator may return a ``"state"`` (any picklable object): it is saved with the
row and handed back as ``warm["state"]`` to the next point of the chain. When a
solver's API changes, only its adapter here changes. A new evaluator is added with
:func:`register_method`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Protocol

from ..engine.model import Engine
from ..errors import FreepistonError
from ..results import PERIODIC, SolverResult, result_figures
from ..values import finite_float

RESULT_KEYS = (
    "status", "frequency_hz", "piston_amplitude_m", "displacer_amplitude_m", "stroke_ratio",
    "phase_deg", "power_indicated_w", "power_useful_w", "power_dissipated_w", "heat_in_w",
    "efficiency", "T_wh_k", "T_wk_k", "power_turbulent_w", "message",
)
PHYSICS = ("full", "matched")


class MethodUnavailableError(FreepistonError):
    """The solver behind a method cannot run with the settings asked for (e.g. a physics
    it does not model)."""

    def __init__(self, method: str, reason: str):
        self.method = method
        super().__init__(f"method {method!r} is not available: {reason}")


@dataclass(frozen=True)
class PointInput:
    """One sweep point: the engine, and the source and overrides it was built from."""

    engine: Engine
    source: str
    overrides: Mapping[str, object] = field(default_factory=dict)
    elements: str = "all"
    physics: str = "full"


class Method(Protocol):
    """What a sweep needs from a solver."""

    name: str

    def check(self) -> None:
        """Raise :class:`MethodUnavailableError` if the solver cannot run here."""

    def evaluate(self, point: PointInput, warm: Mapping[str, object] | None
                 ) -> dict[str, object]:
        """The result keys of :data:`RESULT_KEYS` at one point."""


def row_of(result: SolverResult) -> dict[str, object]:
    """The sweep row's figures of a solver result (:data:`RESULT_KEYS`)."""
    return result_figures(result, RESULT_KEYS)


# --- the adapters -------------------------------------------------------------------------
class LinearizedMethod:
    """Equivalent linearization (seed 000), warm-started from the previous point's row."""

    name = "linearized"

    def __init__(self, elements: str = "all", physics: str = "full"):
        self.elements = elements

    def check(self) -> None:
        from ..linearized.elements import parse_elements

        parse_elements(self.elements)

    @staticmethod
    def guess(m, warm: Mapping[str, object] | None):
        """The solver's unknowns ``[ln(X_p/X_ref), r, phi, w/w_ref, T_wh/T_h, T_wk/T_k]``
        from a result row (relative motions: exact for a fixed casing, a guess otherwise)."""
        import numpy as np

        if not warm or warm.get("status") != PERIODIC:
            return None
        values = [finite_float(warm.get(k)) for k in ("piston_amplitude_m", "stroke_ratio",
                                                  "phase_deg", "frequency_hz")]
        if any(v is None for v in values) or values[0] <= 0:
            return None
        xp, r, phase, f = values
        u = [math.log(xp / m.x_ref), r, math.radians(phase), 2 * math.pi * f / m.w_ref]
        if m.heat:
            twh, twk = finite_float(warm.get("T_wh_k")), finite_float(warm.get("T_wk_k"))
            if twh is None or twk is None:
                return None
            u += [twh / m.t_hot, twk / m.t_cold]
        return np.array(u)

    def evaluate(self, point: PointInput, warm: Mapping[str, object] | None
                 ) -> dict[str, object]:
        from ..linearized.solver import machine, solve_machine

        m = machine(point.engine, self.elements)
        result = solve_machine(m, self.guess(m, warm))
        data = row_of(result)
        data["power_turbulent_w"] = result.coefficients.get("W_dis_tr")
        return data


def _nodal_options(physics: str, warm: Mapping[str, object] | None):
    from ..nodal.model import NodalOptions

    kwargs: dict[str, object] = {"physics": physics}
    amplitude = finite_float(warm.get("displacer_amplitude_m")) if warm and \
        warm.get("status") == PERIODIC else None
    if amplitude:  # start near the previous limit cycle: a shorter transient
        kwargs["initial_displacement"] = amplitude
    return NodalOptions(**kwargs)


class NodalMethod:
    """Nodal time-domain solver integrated to its periodic steady state (brute force).

    ``physics="matched"`` runs the nodal model under the linearized model's
    assumptions (``freepiston simulate --physics matched``). A warm start sets the
    initial displacer displacement to the previous point's amplitude.
    """

    name = "nodal"

    def __init__(self, elements: str = "all", physics: str = "full"):
        if physics not in PHYSICS:
            from ..errors import EngineInputError

            raise EngineInputError("--physics", physics, "allowed: " + ", ".join(PHYSICS))
        self.physics = physics

    def check(self) -> None:
        _nodal_options(self.physics, None)

    def evaluate(self, point: PointInput, warm: Mapping[str, object] | None
                 ) -> dict[str, object]:
        from ..nodal.solver import simulate

        return row_of(simulate(point.engine, _nodal_options(self.physics, warm)))


def limit_cycle_data(cycle: SolverResult, state: bool) -> dict[str, object]:
    """A limit cycle as a sweep row; with ``state``, the cycle itself as the next point's
    warm start when it is still on the branch (a collided cycle is)."""
    from ..limit_cycle.continuation import on_branch

    data = row_of(cycle)
    if state and on_branch(cycle):  # also a cycle beyond a stroke limit: still the branch
        data["state"] = cycle  # the next point's warm start (saved with the row)
    return data


class ShootingMethod:
    """Limit cycle by shooting (``freepiston.limit_cycle.continue_from``), continued
    along the sweep: each point starts Newton from the previous point's cycle, kept
    as the row's state (saved on file, so a resumed sweep continues the same way), and
    starts cold if that fails. Floquet multipliers are computed; ``stable`` is in the
    solver's own result."""

    name = "shooting"

    def __init__(self, elements: str = "all", physics: str = "full"):
        if physics != "full":
            raise MethodUnavailableError(self.name, f"no physics={physics!r} in the "
                                         "limit-cycle solver")

    def check(self) -> None:
        """Nothing to check: the physics was checked on construction."""

    def evaluate(self, point: PointInput, warm: Mapping[str, object] | None
                 ) -> dict[str, object]:
        from ..limit_cycle.continuation import continue_from

        guess = warm.get("state") if warm else None
        return limit_cycle_data(continue_from(point.engine, guess), state=True)


class IntegrationMethod(ShootingMethod):
    """The limit-cycle model integrated to its periodic steady state (brute force,
    ``freepiston.limit_cycle.steady_by_integration``): the reference of ``shooting``,
    same model and same summary."""

    name = "integration"

    def evaluate(self, point: PointInput, warm: Mapping[str, object] | None
                 ) -> dict[str, object]:
        from ..limit_cycle import steady_by_integration

        return limit_cycle_data(steady_by_integration(point.engine), state=False)


class HarmonicMethod:
    """Periodic state by harmonic balance (``freepiston.harmonic``), continued along the
    sweep: each point starts Newton from the previous point's state (kept as the row's
    state) along the branch's tangent, and where that fails or lands on another sheet the
    branch is traced by pseudo-arclength between the two points
    (:func:`freepiston.harmonic.continuation.next_on_branch`), so that folds are found and
    reported (``events``) and every point carries the number of its ``branch``. The whole
    sweep is one chain (``whole_chain``): a fold between two chains would go unseen.
    The rows carry no multipliers (:data:`RESULT_KEYS`), so the points are solved without
    Hill's stability (its matrix exponential costs several times the solve on a fine
    grid): ``freepiston periodic`` gives it at a point."""

    name = "harmonic"
    whole_chain = True

    def __init__(self, elements: str = "all", physics: str = "full"):
        from ..harmonic import HarmonicOptions

        self.options = HarmonicOptions(physics=physics, stability=False)

    def check(self) -> None:
        """Nothing to check: the solver has no optional dependency."""

    def evaluate(self, point: PointInput, warm: Mapping[str, object] | None
                 ) -> dict[str, object]:
        from ..harmonic import find_periodic_state
        from ..harmonic.continuation import next_on_branch
        from ..harmonic.solver import WARM_START

        previous = warm.get("state") if warm else None
        path = str(warm.get("parameter")) if warm else ""
        events: list[str] = []
        folds: list[float] = []
        if _on_a_cycle(previous) and path in point.overrides:
            step = next_on_branch(point.engine, path, previous, float(warm["value"]),
                                  float(point.overrides[path]), self.options)
            state, events, same = step.state, step.events, step.same_branch
            folds = [float(f.parameter) for f in step.folds]
        else:  # no cycle before, or no field to continue in: a warm start at most
            guess = previous if _on_a_cycle(previous) else None
            state = find_periodic_state(point.engine, self.options, guess=guess)
            same = guess is not None and state.tried[:1] == [f"{WARM_START}: converged"]
        data = row_of(state)
        branch = int(warm["branch"]) if warm and warm.get("branch") is not None else None
        if state.status in ("ok", "collision"):
            data["branch"] = branch if same and branch else (branch or 0) + 1
        else:
            data["branch"] = branch  # no cycle here: the count goes on at the next one
        data["events"] = "; ".join(events)
        data["folds"] = ";".join(repr(v) for v in folds)
        if state.coefficients is not None:
            data["state"] = state  # the next point's warm start (saved with the row)
        return data


def _on_a_cycle(state: object) -> bool:
    """A harmonic-balance state with a cycle to continue from."""
    return getattr(state, "coefficients", None) is not None and \
        getattr(state, "status", "") in ("ok", "collision")


def nonlinear_method(elements: str = "all", physics: str = "full") -> Method:
    """The nonlinear solver at its best for ``physics``: the limit cycle by shooting with
    continuation (``full``), or the nodal model run to its periodic steady state
    (``matched``, which the shooting code does not model)."""
    if physics == "full":
        return ShootingMethod(elements, physics)
    return NodalMethod(elements, physics)


MethodFactory = Callable[..., Method]
_METHODS: dict[str, MethodFactory] = {
    "linearized": LinearizedMethod, "nonlinear": nonlinear_method, "shooting": ShootingMethod,
    "nodal": NodalMethod, "integration": IntegrationMethod, "harmonic": HarmonicMethod,
}


def register_method(name: str, factory: MethodFactory) -> None:
    """Make ``factory(elements=..., physics=...)`` available as sweep method ``name``."""
    _METHODS[name] = factory


def method_names() -> tuple[str, ...]:
    return tuple(_METHODS)


def make_method(name: str, elements: str = "all", physics: str = "full") -> Method:
    """The evaluator for ``name``; unknown names are an input error."""
    if name not in _METHODS:
        from ..errors import EngineInputError

        raise EngineInputError("--method", name, "allowed: both, " + ", ".join(_METHODS))
    return _METHODS[name](elements=elements, physics=physics)
