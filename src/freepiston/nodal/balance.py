"""Force balance of the bodies at a prescribed motion: what a free engine needs to run it.

In the ``kinematic`` mode the motions are imposed, so the gas forces on the bodies are
outputs. Their first harmonics say whether a *free* engine would run that motion: a body
``m y'' = F_gas - c y' - k y`` in periodic motion ``y = Re(Y e^{i w t})`` needs

    k_gas = -Re(F_1 / Y)                    (in-phase gas force per unit displacement)
    m_req = (k_gas + k) / w^2               (the mass that resonates at the imposed w;
                                             k: the body's spring and the load's stiffness)
    P_gas = mean(F_gas y') = (w/2) Im(F_1 conj(Y))   (exact for sinusoidal y)
    c_req = 2 P_gas / (w |Y|)^2             (the damping that absorbs P_gas)

with ``F_1`` the first Fourier coefficient of the gas force over the last cycle. For
the piston ``F_gas = (p_c - p_b) A_p``; for the displacer
``F_gas = p_e A_d - p_c (A_d - A_r) - p_gs A_r`` (the forces of docs/nodal.md). A
motion measured on a free engine is consistent with the model when ``m_req`` is the
body's mass and ``c_req`` the damping the engine has (the load and the body's own
damping): the balance names the body, and the force, where model and engine part.
``P_gas`` of the two bodies adds up to the indicated power plus the work the gas spring
and bounce gas do on the bodies (``power_springs_w``; zero over a periodic cycle of
sealed lossless springs). A body that does not move (amplitude 0) has no balance.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..engine.model import Engine
from ..errors import EngineInputError
from ..physics.loads import EquivalentLoad, equivalent_load
from .results import NodalResult

SAMPLES = 720  # samples of the last cycle when the recorded ones are not uniform
# the series' columns the balance reads: the motions and the pressures on the bodies
COLUMNS = ("y_p_m", "y_d_m", "pressure_expansion_pa", "pressure_compression_pa",
           "pressure_bounce_pa", "pressure_gas_spring_pa")


@dataclass(frozen=True)
class BodyBalance:
    """First-harmonic balance of one body at the imposed motion (SI units)."""

    body: str
    frequency_hz: float
    amplitude_m: float
    gas_stiffness_n_per_m: float
    gas_power_w: float
    mass_kg: float
    required_mass_kg: float
    damping_n_s_per_m: float
    required_damping_n_s_per_m: float
    free_frequency_hz: float | None

    def to_dict(self) -> dict:
        return asdict(self)


def body_balance(engine: Engine, result: NodalResult) -> dict[str, BodyBalance]:
    """Balance of each prescribed body over the last cycle of ``result``.

    ``kinematic`` runs give the piston and the displacer, ``driven`` runs the displacer.
    ``engine`` is the engine the result was computed for; its masses, springs and
    dampings are the references (the piston's damping includes a dashpot load). A
    crank-driven engine has none: its bodies are nominal (docs/kinematic-engines.md).
    """
    bodies = prescribed_bodies(engine, result.mode)
    if not bodies:
        return {}
    if result.series is None or not result.cycles:
        raise EngineInputError("result", result.status, "a run with a recorded cycle")
    frequency = result.cycles[-1].frequency_hz
    return period_balance(engine, bodies, frequency, _last_cycle(result, frequency))


def prescribed_bodies(engine: Engine, mode: str) -> tuple[str, ...]:
    """The bodies whose motion ``mode`` prescribes (none on a crank-driven engine, whose
    bodies are nominal); any other mode is an input error."""
    bodies = {"kinematic": ("piston", "displacer"), "driven": ("displacer",)}.get(mode)
    if bodies is None:
        raise EngineInputError("mode", mode, "a prescribed motion: kinematic or driven")
    return () if engine.drive is not None else bodies


def period_balance(engine: Engine, bodies: tuple[str, ...], frequency: float,
                   columns: dict[str, np.ndarray]) -> dict[str, BodyBalance]:
    """Balance of each of ``bodies`` (``piston``, ``displacer``) over one period given as
    :data:`COLUMNS` on uniform samples (end point excluded) at ``frequency`` (Hz): the
    part of :func:`body_balance` that does not care which solver made the period (a
    stepped run's last cycle, a harmonic-balance series)."""
    forces = _gas_forces(engine, columns)
    return {b: _balance(engine, b, frequency, columns[f"y_{b[0]}_m"], forces[b])
            for b in bodies if np.ptp(columns[f"y_{b[0]}_m"]) > 0.0}


def _last_cycle(result: NodalResult, frequency: float) -> dict[str, np.ndarray]:
    """The :data:`COLUMNS` on uniform samples of the last full period (end point dropped).

    The recorded samples are used as they are when they are uniform (the dense output of
    the prescribed modes); otherwise the columns are interpolated onto ``SAMPLES`` points.
    """
    t, index = np.unique(result.series.time, return_index=True)
    cols = {k: result.series.columns[k][index] for k in COLUMNS}
    period = 1.0 / frequency
    if t[-1] - t[0] < period * (1.0 - 1e-9):
        raise EngineInputError("result", result.status, "a recorded series of a full cycle")
    inside = t >= t[-1] - period * (1.0 + 1e-9)
    step = np.diff(t[inside])
    if np.ptp(step) <= 1e-6 * step.mean():
        return {k: v[inside][:-1] for k, v in cols.items()}
    grid = t[-1] - period + period * np.arange(SAMPLES) / SAMPLES
    return {k: np.interp(grid, t, v) for k, v in cols.items()}


def _gas_forces(engine: Engine, c: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    ap, ad, ar = engine.piston.area, engine.displacer.area, engine.displacer.rod_area
    p_e, p_c = c["pressure_expansion_pa"], c["pressure_compression_pa"]
    return {"piston": (p_c - c["pressure_bounce_pa"]) * ap,
            "displacer": p_e * ad - p_c * (ad - ar) - c["pressure_gas_spring_pa"] * ar}


def _balance(engine: Engine, body: str, frequency: float, y: np.ndarray,
             force: np.ndarray) -> BodyBalance:
    w = 2.0 * math.pi * frequency
    phase = np.exp(-1j * 2.0 * math.pi * np.arange(y.size) / y.size)
    y1, f1 = 2.0 * np.mean(y * phase), 2.0 * np.mean(force * phase)
    part = getattr(engine, body)
    load = equivalent_load(engine.load, w) if body == "piston" else EquivalentLoad(0, 0, 1)
    k_gas = -float((f1 / y1).real)
    k_total = k_gas + part.spring_stiffness + load.stiffness
    power = 0.5 * w * float((f1 * np.conj(y1)).imag)
    damping = part.damping + load.damping
    return BodyBalance(body, frequency, float(abs(y1)), k_gas, power, part.mass,
                       k_total / w**2, damping, float(2.0 * power / (w * abs(y1)) ** 2),
                       math.sqrt(k_total / part.mass) / (2.0 * math.pi) if k_total > 0 else None)
