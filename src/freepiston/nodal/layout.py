"""Index constants shared by the model assembly, the compiled kernels and the NumPy reference.

The nodal model is held in three flat arrays:

* ``scal`` (float64): scalar parameters, indexed by the ``S_*`` constants;
* ``cell`` (float64, shape ``(NCELL_ROWS, n_cells)``): per-cell parameters, rows ``C_*``;
* ``ip`` (int64): counts and state offsets, indexed by the ``I_*`` constants.

Gas cells are numbered from the expansion space (0) through heater, regenerator and
cooler cells to the compression space (``n_cells - 1``); flow ``j`` runs from cell
``j`` to cell ``j + 1`` (positive from hot to cold).
"""

from __future__ import annotations

# --- operating modes ---------------------------------------------------------
MODE_FREE = 0
MODE_DRIVEN = 1  # piston locked, displacer motion prescribed
MODE_DRIVEN_PRESSURE = 2  # piston locked, displacer driven by an oscillating gas-spring pressure
MODE_KINEMATIC = 3  # both motions prescribed

# --- cell thermal models -------------------------------------------------------
WALL_ADIABATIC = 0
WALL_FIXED = 1
WALL_MATRIX = 2
WALL_FLUID = 3  # wall at the local temperature of an external fluid stream

HT_NONE = 0
HT_TUBE = 1
HT_MATRIX = 2

THERMAL_NORMAL = 0
THERMAL_ISOTHERMAL = 1  # every cell held at its nominal temperature
THERMAL_IDEAL = 2  # exchanger cells held at their nominal temperature, working spaces adiabatic

LOAD_DASHPOT = 0
LOAD_ALTERNATOR = 1

# --- integrators (NodalOptions.method) --------------------------------------------
METHOD_DOPRI5 = 0  # explicit Dormand-Prince 5(4)
METHOD_ROSENBROCK = 1  # ROS34PW2 Rosenbrock W-method, L-stable
METHODS = {"dopri5": METHOD_DOPRI5, "rosenbrock": METHOD_ROSENBROCK}

# --- scalar parameters ---------------------------------------------------------
(
    S_R, S_CV, S_B, S_VISC_KIND, S_VISC_A, S_VISC_B, S_SUTH_T0, S_SUTH_S, S_PR, S_CP,
    S_AP, S_AD, S_AR, S_MP, S_MD, S_MC, S_KP, S_KD, S_CPD, S_CDD, S_KM, S_CMD, S_CASING_FREE,
    S_VGS0, S_VB0, S_PGS0, S_PB0, S_NGS, S_NB,
    S_LOAD_KIND, S_LD_D, S_LD_ND, S_LD_S, S_LD_NS,
    S_ALT_K, S_ALT_RC, S_ALT_LC, S_ALT_R, S_ALT_INVC,
    S_MODE, S_OMEGA, S_XP, S_XD, S_PHI, S_PDRIVE, S_THERMAL,
    S_FLUID_TIN_H, S_FLUID_C_H, S_FLUID_TIN_K, S_FLUID_C_K,
    S_LIM_P, S_LIM_D, S_RE_LAM,
    S_RHO_GS0, S_RHO_B0, S_G_GS, S_G_B, S_PORT_GS, S_PORT_B,
    S_COND_KIND, S_COND_K0, S_COND_KP, S_COND_E, S_COND_EP,
    S_TCOND_H, S_TCOND_K,  # end temperatures of the regenerator's axial conduction
    S_SEAL_GS, S_SEAL_B,  # geometric conductances (m^3) of the rod and piston clearance seals
    S_SHUTTLE, S_APPENDIX,  # displacer gap: C of C y_d^2 (W/m^2), K of K p_e'^2 (W s^2/Pa^2)
    S_SEAL_BODY,  # geometric conductance (m^3) of the leak past the displacer body
    NSCAL,
) = range(72)

# --- per-cell rows ---------------------------------------------------------------
(
    C_V0, C_DVP, C_DVD, C_AW, C_AFLOW, C_DH, C_FLAM, C_FTUR, C_HALF_I, C_HT, C_NUA, C_NUB,
    C_TWALL, C_WALL, C_MATIDX, C_CM, C_TNOM, C_HTMULT, C_ACC, C_RECON, C_ISO, C_FMU, C_FRHO,
    C_TFACE,  # column j: fixed temperature carried by flow j (> 0), ideal exchangers
    C_GAX,  # column j: axial solid conductance (W/K) between the nodes of cells j and j + 1
    C_GWALL,  # source (C_TWALL) to gas-side wall conductance (W/K) of a WALL_FIXED cell; 0: none
    NCELL_ROWS,
) = range(27)

# --- integer parameters -----------------------------------------------------------
(
    I_N, I_NH, I_NR, I_NK, I_OM, I_OU, I_OF, I_OT, I_OMECH, I_OALT, I_OACC, I_NPHYS, I_NY,
    I_OSPR, I_NSPR,
    NIP,
) = range(16)

# --- mechanical state order (offset I_OMECH) ------------------------------------------
M_YP, M_VP, M_YD, M_VD, M_XC, M_VC = range(6)
NMECH = 6
NALT = 2  # alternator current and capacitor charge
# gas masses of gas spring and bounce space (offset I_OSPR; present only with a leak: I_NSPR = 2)
SP_GS, SP_B = range(2)
NSPR = 2

# --- cycle integrals (offset I_OACC) ------------------------------------------------
(
    A_WE, A_WC, A_QE, A_QH, A_QR, A_QK, A_QC, A_DISS, A_LOAD, A_USEFUL, A_MECH, A_SPRING,
    A_HLEAK, A_QCOND_H, A_QCOND_K, A_SEAL, A_SHUTTLE, A_APPENDIX,
    A_HREG_H, A_HREG_K,  # enthalpy carried into the regenerator at its hot and cold faces
    A_BODY_SEAL,  # enthalpy carried past the displacer body, expansion to compression space
    NACC,
) = range(22)

ACC_NAMES = (
    "work_expansion", "work_compression", "heat_expansion", "heat_heater", "heat_regenerator",
    "heat_cooler", "heat_compression", "dissipation_flow", "work_load", "work_useful",
    "dissipation_mechanical", "work_springs", "enthalpy_leak", "conduction_hot", "conduction_cold",
    "dissipation_seals", "heat_shuttle", "heat_appendix_gap",
    "enthalpy_regenerator_hot", "enthalpy_regenerator_cold", "enthalpy_body_seal",
)
