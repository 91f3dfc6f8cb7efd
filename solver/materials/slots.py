"""Slot layout of the packed parameter table used by the numba kernels.

:func:`solver.materials.pack_materials` writes one row of ``NPARAM`` float64 values per
material; kernels read ``params[mat_id[i], SLOT]``. All values are SI (Pa, kg/m^3, K, J/kg/K,
1/s) or dimensionless. Slots of the other model family are zero (a metal row has zero JH-2
slots and vice versa). The layout is part of the public interface: append, never renumber.
"""

#: material family codes stored in slot ``KIND``
KIND_METAL = 0  # Johnson-Cook strength + Johnson-Cook failure + Mie-Grueneisen EOS
KIND_CERAMIC = 1  # Johnson-Holmquist 2 (strength, damage, polynomial EOS with bulking)

# --- common ------------------------------------------------------------------------------------
KIND = 0  #: family code (KIND_METAL or KIND_CERAMIC), stored as a float
RHO0 = 1  #: reference density rho0 (kg/m^3)
SHEAR = 2  #: shear modulus G (Pa)
BULK = 3  #: bulk modulus at the reference state (Pa): rho0 c0^2 (metal) or K1 (ceramic)
CP = 4  #: specific heat (J/kg/K)
TAYLOR_QUINNEY = 5  #: fraction of plastic work turned into heat (-)
T_ROOM = 6  #: reference (room) temperature (K)

# --- Johnson-Cook strength ---------------------------------------------------------------------
JC_A = 7  #: yield stress A (Pa)
JC_B = 8  #: hardening modulus B (Pa)
JC_N = 9  #: hardening exponent n (-)
JC_C = 10  #: strain-rate coefficient C (-)
JC_M = 11  #: thermal-softening exponent m (-)
JC_EPS0 = 12  #: reference strain rate (1/s)
JC_TMELT = 13  #: melting temperature (K)

# --- Johnson-Cook failure ----------------------------------------------------------------------
JCF_D1 = 14
JCF_D2 = 15
JCF_D3 = 16
JCF_D4 = 17
JCF_D5 = 18
JCF_TRIAX_CAP = 19  #: triaxiality above which eq. 24 (constant) replaces eq. 23 (1.5)
JCF_EFMIN = 20  #: lower bound of the failure strain (-)
SPALL = 21  #: hydrostatic tension (Pa, positive) that fails an intact metal point; inf = off

# --- Mie-Grueneisen ----------------------------------------------------------------------------
MG_C0 = 22  #: bulk sound speed c0 (m/s)
MG_S = 23  #: Us-up slope s (-)
MG_GAMMA0 = 24  #: Grueneisen gamma0 (-), with gamma rho = gamma0 rho0

# --- Johnson-Holmquist 2 -----------------------------------------------------------------------
JH_A = 25  #: intact strength coefficient A (-)
JH_B = 26  #: fractured strength coefficient B (-)
JH_C = 27  #: strain-rate coefficient C (-)
JH_M = 28  #: fractured strength exponent M (-)
JH_N = 29  #: intact strength exponent N (-)
JH_EPS0 = 30  #: reference strain rate (1/s)
JH_T = 31  #: maximum hydrostatic tension T (Pa, positive)
JH_SFMAX = 32  #: cap of the normalised fractured strength (-)
JH_SIMAX = 33  #: cap of the normalised intact strength (-)
JH_HEL = 34  #: Hugoniot elastic limit (Pa)
JH_PHEL = 35  #: pressure at the HEL used to normalise pressure (Pa)
JH_SIGHEL = 36  #: equivalent stress at the HEL, 1.5 (HEL - PHEL) (Pa)
JH_BETA = 37  #: bulking factor beta (-)
JH_D1 = 38  #: damage constant D1 (-)
JH_D2 = 39  #: damage exponent D2 (-)
JH_K1 = 40  #: EOS K1 (Pa)
JH_K2 = 41  #: EOS K2 (Pa)
JH_K3 = 42  #: EOS K3 (Pa)
JH_EFMIN = 43  #: lower bound of the plastic strain to fracture (-)
JH_EFMAX = 44  #: upper bound of the plastic strain to fracture (-)
JH_FS = 45  #: erosion criterion FS of the Abaqus JH-2 input (-); stored, not used by the kernel

# --- erosion (any family) ---------------------------------------------------------------------
EROSION_STRAIN = 46  #: equivalent plastic strain at which a point is eroded (-); <= 0 or 1e30: off

#: number of slots per material row
NPARAM = 47
