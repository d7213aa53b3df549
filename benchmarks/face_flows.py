"""The mass flow at each face of the gas circuit: the lumped model's first-order flows
(``passage_flows``, docs/linearized.md, section 4) against the nodal model's, at the nodal
model's own operating point, and seed 000's one circuit flow beside them.

The nodal model runs on the file's grid, its bodies driven through the motion of its
free periodic state (harmonic balance) to its periodic state (time domain), and each
face's mass flow is reduced to its fundamental; the lumped flows are
``i w (p0/R) u`` of :func:`freepiston.linearized.kernel.face_flows` at the same motion
(its exchanger temperatures solved there), the one circuit flow ``rho(T_ref) V_w``.
Phases in degrees from the displacer's motion.

    PYTHONPATH=src python benchmarks/face_flows.py [ENGINE ...]
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from freepiston import load_engine
from freepiston.harmonic import HarmonicOptions, find_periodic_state
from freepiston.linearized import kernel as kn
from freepiston.linearized import parameters as par_index
from freepiston.linearized.kernel import O
from freepiston.linearized.solver import machine
from freepiston.nodal import NodalOptions, simulate
from lumping_ladder import lumped_at

FACES = ("expansion-heater", "heater-regenerator", "regenerator-cooler",
         "cooler-compression")


def nodal_face_flows(engine, motion: dict) -> list[complex]:
    """The fundamentals (kg/s, towards the expansion space) of the nodal faces' mass flows
    at the end of each exchanger, in the order of :data:`FACES`."""
    res = simulate(engine, NodalOptions(mode="kinematic", max_cycles=400, **motion))
    if res.status != "ok":
        raise RuntimeError(f"nodal run: {res.status}: {res.message}")
    t, col = res.series.time, res.series.columns
    w = 2 * math.pi * motion["frequency"]
    last = t >= t[-1] - 1.0 / motion["frequency"]
    tt = t[last]

    def fundamental(name):
        return 2 * np.trapezoid(col[name][last] * np.exp(-1j * w * tt), tt) / (tt[-1] - tt[0])

    names = [k for k in col if k.startswith("mdot_")]
    picks = [next(k for k in names if k.startswith("mdot_expansion_")),
             next(k for k in names if k.startswith("mdot_heater") and "_regenerator_0_" in k),
             next(k for k in names if k.startswith("mdot_regenerator") and "_cooler_0_" in k),
             next(k for k in names if k.endswith("_compression_kg_per_s"))]
    ref = np.conj(fundamental("y_d_m"))
    ref /= abs(ref)
    return [-fundamental(k) * ref for k in picks]  # the columns count towards compression


def lumped_face_flows(engine, motion: dict) -> tuple[list[complex], complex]:
    """The lumped first-order face flows (kg/s) and the one circuit flow at ``motion``."""
    w = 2 * math.pi * motion["frequency"]
    xp, xd, phi = motion["piston_amplitude"], motion["displacer_amplitude"], motion["phase"]
    lum = lumped_at(engine, "all", (xp, xd / xp, phi, w))
    m = machine(engine, "all")
    par, twh, twk = m.par, lum["t_h"], lum["t_k"]
    o = m.evaluate(xp, xd / xp, phi, w, twh, twk).copy()
    yph = o[O.Yp] * complex(math.cos(o[O.theta]), -math.sin(o[O.theta]))
    y = np.array([yph, complex(o[O.Yd])])
    p0, te, tc = o[O.p_w0], o[O.T_e], o[O.T_c]
    n_e, n_c = kn.space_indices(par, te, tc, p0, w, par[par_index.GAMMA])
    m_mean = kn.mean_mass_flow(par, p0, o[O.Vdot_max], twh, twk)[1]
    s_h, s_k = kn.exchanger_volumes(par, p0, m_mean, w, twh, twk)
    pi = o[O.b_w] * np.array([complex(o[O.P_p], o[O.P_p_im]),
                              complex(o[O.P_d], o[O.P_d_im])]) / p0
    flows = kn.face_flows(par, pi, te, tc, par[par_index.VE0] / (n_e * te),
                          par[par_index.VC0] / (n_c * tc), s_h, s_k)
    scale = 1j * w * p0 / par[par_index.RGAS]
    ap, ad, ar = par[par_index.AP], par[par_index.AD], par[par_index.AR]
    circuit = scale * (-ap * y[0] + (2 * ad - ar) * y[1]) / (twh + twk)
    return [scale * complex(row @ y) for row in flows], circuit


def _polar(z: complex) -> str:
    return f"{abs(z):.4g}, {math.degrees(np.angle(z)):.1f}"


def _relative(z: complex, ref: complex) -> str:
    return f"{100 * (abs(z) / abs(ref) - 1):+.1f} %, {math.degrees(np.angle(z / ref)):+.1f} deg"


def rows(name: str) -> list[str]:
    """The table of one engine."""
    engine = load_engine(name)
    free = find_periodic_state(engine, HarmonicOptions(stability=False))
    s = free.summary
    motion = dict(frequency=1.0 / free.period, piston_amplitude=s.piston_amplitude_m,
                  displacer_amplitude=s.displacer_amplitude_m,
                  phase=math.radians(s.phase_deg))
    nodal = nodal_face_flows(engine, motion)
    lumped, circuit = lumped_face_flows(engine, motion)
    out = [f"**{name}** at the nodal operating point ({motion['frequency']:.4g} Hz, X_p "
           f"{1e3 * s.piston_amplitude_m:.4g} mm, X_d {1e3 * s.displacer_amplitude_m:.4g} mm, "
           f"{s.phase_deg:.4g} deg); one circuit flow: {abs(circuit):.4g} kg/s at "
           f"{math.degrees(np.angle(circuit)):.1f} deg", "",
           "| face | nodal (kg/s, deg) | lumped (kg/s, deg) | lumped - nodal | "
           "one flow - nodal |", "|---|---|---|---|---|"]
    for face, a, b in zip(FACES, lumped, nodal, strict=True):
        out.append(f"| {face} | {_polar(b)} | {_polar(a)} | {_relative(a, b)} | "
                   f"{_relative(circuit, b)} |")
    return [*out, ""]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("engines", nargs="*", default=["re1000", "spre"])
    for name in parser.parse_args().engines:
        print("\n".join(rows(name)))


if __name__ == "__main__":
    main()
