"""The stabilizing elements of seed 000, each switchable on its own.

``--elements all`` keeps every element, ``--elements none`` is the seed's linear
case (all a, b = 1, no turbulent pressure drop, isothermal working spaces, ideal
heat exchangers), and a comma list keeps only the named ones.
"""

from __future__ import annotations

from dataclasses import astuple, dataclass, fields

from ..errors import EngineInputError

ELEMENT_NAMES = (
    "gas", "gas_spring", "bounce", "pressure_drop", "load", "adiabatic", "heat_transfer",
    "gas_inertia", "thermal_lag", "conduction", "seal_leakage", "seal_drag",
    "shuttle", "appendix_gap", "exchanger_walls", "body_seal", "wall_heat_transfer",
    "friction_state", "charge_exchange", "passage_flows",
)
SEED_ELEMENTS = ELEMENT_NAMES[:7]  # the stabilizing elements of seed 000


@dataclass(frozen=True)
class Elements:
    """Which stabilizing elements are on (seed 000, section "Stable Operation").

    * ``gas``: nonlinearity of the working-gas pressure (``a_w``, ``b_w``, Eq. 8);
    * ``gas_spring`` / ``bounce``: nonlinearity of ``p_gs`` / ``p_b`` (``b_gs``, ``b_b``);
    * ``pressure_drop``: the turbulent term ``Psi_tr V|V|`` (``b_wD``, Eq. 12);
    * ``load``: load exponents ``n_S``, ``n_D`` (``b_ld,S``, ``b_ld,D``, Eq. 19);
    * ``adiabatic``: adiabatic instead of isothermal working spaces;
    * ``heat_transfer``: finite heater, cooler and regenerator effectiveness (Eqs. 43-44);
    * ``gas_inertia``: the inertia of the gas accelerated through heater, regenerator and
      cooler;
    * ``thermal_lag``: finite gas-to-wall heat transfer inside the exchangers at the
      frequency of the motion: exchanger gas between isothermal and adiabatic, and gas
      carried along the regenerator's gradient without taking the matrix temperature.

    * ``conduction``: the static heat leak through the regenerator matrix and housing and
      the cylinder and displacer walls (``engine.conduction``, docs/physics.md).

    * ``seal_leakage``: laminar blow-by through the piston and rod clearance seals
      (``engine.seals``), a flow conductance between the compression space and the bounce
      space or gas spring: a damping of the motion (docs/linearized.md, "Seal leakage");
    * ``seal_drag``: the Couette drag of the same seals, added to the bodies' damping;
    * ``shuttle`` and ``appendix_gap``: the heat the displacer gap (``engine.displacer_gap``)
      carries from the hot to the cold end, by the displacer's motion along the gradient
      (``~ X_d^2``) and by the gas the pressure swing pumps into it (``~ p_a^2``):
      amplitude-dependent heat leaks (docs/physics.md, "The displacer gap").
    * ``exchanger_walls``: the heater's and cooler's tube walls and outside films
      (``engine.heater.wall``, ``engine.cooler.wall``) in series with the gas-side film of
      Eqs. (43)-(44): the exchangers' gas temperatures shift by the heat over the wall's
      conductance (docs/linearized.md, section 7; with ``heat_transfer``);
    * ``body_seal``: the laminar leak past the displacer body from the expansion to the
      compression space, driven by the pressure drop of the exchangers: the enthalpy it
      carries past the regenerator adds to the heater's and cooler's heat
      (docs/linearized.md, section 7);
    * ``wall_heat_transfer``: the gas spaces' heat exchange with their walls by the
      complex Nusselt number, the describing function of the nodal law: in the gas spring
      and bounce space a complex stiffness, whose imaginary part is the hysteresis loss
      (off for a volume whose ``hysteresis_damping`` the file gives); in the adiabatic
      expansion and compression spaces a complex index in the working gas's compliance
      and the cycle-mean heat through each wall, in parallel with heater and cooler
      (docs/linearized.md, "Wall heat transfer").
    * ``friction_state``: the pressure-drop coefficients ``Psi_lm``, ``Psi_tr`` (Eq. 9) at the
      gas's own state, its cycle-mean pressure and the exchangers' gas temperatures
      ``T_wh``, ``T_r``, ``T_wk``, as the nodal model's cells take their friction, instead of
      the file's mean pressure and the source temperatures (docs/linearized.md, section 4).
    * ``charge_exchange``: the working gas, the gas spring and the bounce space share one
      charge, so that at their common mean pressure (Eqs. 23-24) the gas the working gas
      loses by heating up goes to the springs, instead of the springs being re-charged to
      the working gas's mean (docs/linearized.md, section 3).
    * ``passage_flows``: each passage's friction (Eq. 9) at its own first-order mass flow,
      from the working gas's mass balance (the flows at the exchangers' faces and along the
      regenerator's profile, whose gas stores and gives back mass), and at its own gas
      temperature, the regenerator's segment by segment, instead of seed 000's one circuit
      flow ``V_w`` (Eq. 10) at the reference temperature (docs/linearized.md, section 4).

    ``gas_inertia`` and ``thermal_lag`` are not in seed 000 (which neglects them;
    docs/linearized.md, Section 4b). Both are linear, so they do not limit the stroke, but
    they move the critical load. ``conduction`` adds to the heat input and the heat rejected
    and leaves the motion as it is.
    """

    gas: bool = True
    gas_spring: bool = True
    bounce: bool = True
    pressure_drop: bool = True
    load: bool = True
    adiabatic: bool = True
    heat_transfer: bool = True
    gas_inertia: bool = True
    thermal_lag: bool = True
    conduction: bool = True
    seal_leakage: bool = True
    seal_drag: bool = True
    shuttle: bool = True
    appendix_gap: bool = True
    exchanger_walls: bool = True
    body_seal: bool = True
    wall_heat_transfer: bool = True
    friction_state: bool = True
    charge_exchange: bool = True
    passage_flows: bool = True

    @classmethod
    def all(cls) -> Elements:
        return cls()

    @classmethod
    def seed(cls) -> Elements:
        """The seven stabilizing elements of seed 000 (without the two linear extensions)."""
        return cls.only(*SEED_ELEMENTS)

    @classmethod
    def none(cls) -> Elements:
        return cls(*([False] * len(ELEMENT_NAMES)))

    @classmethod
    def only(cls, *names: str) -> Elements:
        for name in names:
            if name not in ELEMENT_NAMES:
                raise EngineInputError("elements", name, "allowed: all, seed, none or a comma "
                                       "list of "
                                       + ", ".join(ELEMENT_NAMES))
        return cls(**{name: name in names for name in ELEMENT_NAMES})

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f.name for f in fields(self) if getattr(self, f.name))

    @property
    def is_linear(self) -> bool:
        """True for the seed's linear case (no element on)."""
        return not any(astuple(self))

    def label(self) -> str:
        if all(astuple(self)):
            return "all"
        if self == Elements.seed():
            return "seed"
        return ",".join(self.names) or "none"


def parse_elements(text: str | Elements | None) -> Elements:
    """``"all"``, ``"seed"`` (seed 000's seven), ``"none"`` or ``"gas,pressure_drop"``."""
    if text is None:
        return Elements.all()
    if isinstance(text, Elements):
        return text
    word = text.strip().lower()
    if word == "all":
        return Elements.all()
    if word == "seed":
        return Elements.seed()
    if word == "none":
        return Elements.none()
    names = [part.strip() for part in word.split(",")]
    if not all(names):
        raise EngineInputError("elements", text, "allowed: all, seed, none or a comma list of "
                               + ", ".join(ELEMENT_NAMES) + " (none: the linear case)")
    return Elements.only(*names)
