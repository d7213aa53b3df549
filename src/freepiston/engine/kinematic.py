"""A crank-driven (kinematic) alpha, beta or gamma engine entered by its volumes.

The ``[kinematic]`` table gives what a classical analysis quotes: swept and clearance
volumes, the phase angle and the speed. This module converts them to the geometry of
the engine model (docs/conventions.md), whose volumes are linear in the displacements
``y_d = X_d sin(wt)`` (displacer, or an alpha's expansion piston) and
``y_p = X_p sin(wt - phi)`` (power or compression piston):

* ``V_e = V_e0 + A_d y_d``, ``V_c = V_c0 + A_p y_p - (A_d - A_r) y_d``;
* ``A_d X_d = V_swd / 2``, ``A_p X_p = V_swp / 2``; the cylinders are square (stroke =
  bore: only the products ``A X`` enter the gas, the split sets the amplitudes reported);
* alpha: ``A_r = A_d`` (the compression space does not see the expansion piston),
  ``V_e0 = V_cle + V_swe/2``, ``V_c0 = V_clc + V_swc/2``;
* gamma: ``A_r = 0``, ``V_c0 = V_clc + V_swd/2 + V_swp/2`` (the clearance is the sum of
  the two cylinders' smallest volumes);
* beta: ``A_r = 0``, ``V_c0 = V_clc + |V_swp/2 e^{-i phi} - V_swd/2|`` (piston and displacer
  share the cylinder: the clearance is the smallest compression volume of the cycle).

The bodies' masses, the buffer spaces and the load do not enter a kinematic run (the
motion is prescribed); they get nominal values (1 kg bodies, isothermal buffer spaces ten
times the swept volumes, no load) and the solvers of free motion refuse such an engine.
"""

from __future__ import annotations

import cmath
import math
from typing import NamedTuple

from ..errors import EngineInputError
from . import model as m

SWEPT_FIELDS = {"alpha": ("expansion_swept_volume", "compression_swept_volume"),
                "beta": ("displacer_swept_volume", "piston_swept_volume"),
                "gamma": ("displacer_swept_volume", "piston_swept_volume")}
NOMINAL_MASS = 1.0  # kg, bodies of a crank-driven engine (not used by a kinematic run)
BUFFER_VOLUMES = 10.0  # buffer spaces, in swept volumes (isothermal, not used either)


def square_cylinder(swept_volume: float) -> tuple[float, float]:
    """Face area and amplitude (half stroke) of a cylinder of stroke = bore."""
    stroke = (4.0 * swept_volume / math.pi) ** (1.0 / 3.0)
    return swept_volume / stroke, 0.5 * stroke


def mid_stroke_volumes(drive: m.CrankDrive) -> tuple[float, float]:
    """``(V_e0, V_c0)`` of the model from the clearance volumes (module docstring)."""
    vd, vp = 0.5 * drive.displacer_swept_volume, 0.5 * drive.piston_swept_volume
    ve0 = drive.expansion_clearance_volume + vd
    if drive.kind == "alpha":
        swing = vp
    elif drive.kind == "gamma":
        swing = vd + vp
    else:
        swing = abs(vp * cmath.exp(-1j * drive.phase) - vd)
    return ve0, drive.compression_clearance_volume + swing


def crank_parts(drive: m.CrankDrive, cold_temperature: float) -> dict[str, object]:
    """The engine sections a crank drive stands for (module docstring)."""
    a_d, x_d = square_cylinder(drive.displacer_swept_volume)
    a_p, x_p = square_cylinder(drive.piston_swept_volume)
    ve0, vc0 = mid_stroke_volumes(drive)

    def body(area: float, amplitude: float, rod: float) -> m.Body:
        return m.Body(NOMINAL_MASS, area, rod, 0.0, 0.0, amplitude)

    def buffer(swept: float) -> m.GasVolume:
        return m.GasVolume(BUFFER_VOLUMES * swept, "isothermal", None, 0.0, cold_temperature)

    return {
        "piston": body(a_p, x_p, 0.0),
        "displacer": body(a_d, x_d, a_d if drive.kind == "alpha" else 0.0),
        "casing": m.Casing(True, math.inf, 0.0, 0.0),
        "expansion_space": m.WorkingSpace(ve0), "compression_space": m.WorkingSpace(vc0),
        "gas_spring": buffer(drive.displacer_swept_volume),
        "bounce_space": buffer(drive.piston_swept_volume),
        "load": m.DashpotLoad(damping=0.0), "drive": drive,
    }


def cycle_mean_factor(engine: m.Engine) -> float:
    """Cycle-mean over mid-stroke pressure of the Schmidt cycle at the crank's motion,
    ``1 / sqrt(1 - delta^2)`` (physics/schmidt.py): a classical analysis quotes the first,
    the engine file's ``mean_pressure`` is the second."""
    from ..physics.schmidt import schmidt_cycle

    motion = crank_motion(engine)
    cycle = schmidt_cycle(engine, motion.piston_amplitude, motion.displacer_amplitude,
                          motion.phase, motion.frequency)
    return cycle.pressure_mean / engine.gas.mean_pressure


class Motion(NamedTuple):
    """A prescribed sinusoidal motion ``y_d = X_d sin(wt)``, ``y_p = X_p sin(wt - phase)``
    (Hz, m, m, rad)."""

    frequency: float
    piston_amplitude: float
    displacer_amplitude: float
    phase: float


def crank_motion(engine: m.Engine) -> Motion:
    """The motion of a crank-driven engine: the amplitudes are the crank throws."""
    d = engine.drive
    return Motion(d.frequency, engine.piston.stroke_limit, engine.displacer.stroke_limit,
                  d.phase)


def smallest_volumes(engine: m.Engine, piston_amplitude: float, displacer_amplitude: float,
                     phase: float) -> dict[str, float]:
    """Smallest volume of each space over the motion: the compression space sees both bodies,
    ``V_c0 - |A_p X_p e^{-i phase} - (A_d - A_r) X_d|``."""
    ap, ad, ar = engine.piston.area, engine.displacer.area, engine.displacer.rod_area
    xp, xd = piston_amplitude, displacer_amplitude
    swing_c = abs(ap * xp * cmath.exp(-1j * phase) - (ad - ar) * xd)
    return {"expansion space": engine.expansion_space.mid_stroke_volume - ad * xd,
            "compression space": engine.compression_space.mid_stroke_volume - swing_c,
            "gas spring": engine.gas_spring.mean_volume - ar * xd,
            "bounce space": engine.bounce_space.mean_volume - ap * xp}


def check_motion(engine: m.Engine, piston_amplitude: float, displacer_amplitude: float,
                 phase: float) -> None:
    """Refuse a prescribed motion that empties a space, or that passes a crank's throw. A
    motion past a free-piston engine's stops is left to the run, which ends at the
    collision."""
    piston_amplitude, displacer_amplitude = float(piston_amplitude), float(displacer_amplitude)
    if engine.drive is None and (piston_amplitude > engine.piston.stroke_limit
                                 or displacer_amplitude > engine.displacer.stroke_limit):
        return
    if engine.drive is not None:
        throw = crank_motion(engine)
        for name, given, limit in (("piston_amplitude", piston_amplitude, throw.piston_amplitude),
                                   ("displacer_amplitude", displacer_amplitude,
                                    throw.displacer_amplitude)):
            if given > limit * (1.0 + 1e-12):
                raise EngineInputError(name, given, f"beyond the crank's throw {limit:.6g} m "
                                       "(the amplitude of the [kinematic] swept volume)")
    for space, volume in smallest_volumes(engine, piston_amplitude, displacer_amplitude,
                                          phase).items():
        if volume <= 0.0:
            raise EngineInputError(
                "piston_amplitude/displacer_amplitude", f"{piston_amplitude:.6g} m / "
                f"{displacer_amplitude:.6g} m at {math.degrees(phase):.4g} deg",
                f"would leave the {space} no volume (smallest {volume:.6g} m^3): lower the "
                "amplitudes or change the phase")


def require_free_bodies(engine: m.Engine, solver: str) -> None:
    """Refuse a crank-driven engine where the bodies' own dynamics are solved."""
    if engine.drive is not None:
        raise EngineInputError(
            "kinematic.type", engine.drive.kind,
            f"a crank-driven engine has no free motion for {solver}; run it with its "
            "prescribed motion (freepiston simulate ENGINE --mode kinematic)")
