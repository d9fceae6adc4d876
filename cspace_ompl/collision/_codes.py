"""Names for the compiled kernels' codes and packed layouts (no numba needed).

Both the kernels (:mod:`._kernels`, compiled by numba or ahead of time) and
their callers (:mod:`._fast`, :mod:`._checker`) read these, so importing them
costs nothing at start-up.

**Status of one state** (``classify``): :data:`FREE`, :data:`HIT`, :data:`UNSURE`.

**Result of an edge or single-state check** (``check_edge``, ``check_state``):
:data:`CHECK_FREE`, :data:`CHECK_HIT`, :data:`CHECK_OUT` (not finite or out of
bounds), :data:`CHECK_UNSURE` (FCL decides the flagged pairs; an edge check is
then resumed), :data:`CHECK_GROW` (the edge's ``proven`` buffer is too short).

**Packed model.** The static arrays of a :class:`._fast.FastPath` live in three
flat buffers -- floats ``F``, integers ``I``, booleans ``B`` -- together with
the scratch arrays of the kernels. One int table ``T`` (rows indexed by the
``S_*`` slot numbers below), stored at the head of ``I``, gives per slot the
offset into its buffer and up to three dimensions: ``T[slot] = (offset, d0, d1,
d2)``. A compiled entry point slices its views out of the buffers and bundles
them into two NamedTuples (the model, the scratch), so a call from Python passes
the states and three buffers instead of forty arrays.
"""

from __future__ import annotations

__all__ = [
    "CHECK_FREE",
    "CHECK_GROW",
    "CHECK_HIT",
    "CHECK_OUT",
    "CHECK_UNSURE",
    "FREE",
    "HIT",
    "UNSURE",
]

# -- per-state status (classify) ------------------------------------------------------
FREE, HIT, UNSURE = 0, 1, 2

# -- results of check_edge / check_state ----------------------------------------------
CHECK_FREE, CHECK_HIT, CHECK_OUT, CHECK_UNSURE, CHECK_GROW = 0, 1, 2, 3, 4

# -- margins (metres) -----------------------------------------------------------------
FREE_MARGIN = 1e-5
HIT_MARGIN = 1e-4

# -- joint type codes -----------------------------------------------------------------
J_FIXED, J_ROT, J_PRISM, J_PLANAR, J_FLOAT = 0, 1, 2, 3, 4
# obstacle kind codes; >= 10: no exact distance, bounded by the AABB only
O_SPHERE, O_BOX, O_CYLINDER, O_CAPSULE, O_AABB = 0, 1, 2, 3, 10
# a point cloud or octomap row (bounded by its AABB; its elements are in the S_CL* slots,
# the cloud's index in OF_PAR)
O_CLOUD = 11
# convex part kinds of the separation proofs
P_VERTS, P_SPHERE, P_BOX, P_CAPSULE, P_CYLINDER = 0, 1, 2, 3, 4

# -- column layout of the packed float rows -------------------------------------------
JF_ORIG, JF_AXIS, JF_MULT, JF_OFF, JF_FRAME, JF_WIDTH = 0, 16, 19, 20, 21, 30
GF_LOCAL, GF_BC, GF_BR, GF_WIDTH = 0, 16, 19, 20
OF_INV, OF_PAR, OF_KIND, OF_LO, OF_HI, OF_WIDTH = 0, 16, 19, 20, 23, 26
# a self pair's table grid: per column (two): lowest grid value, step, 1 / step, and
# the pair's motion radius for that column
PTF_LO0, PTF_H0, PTF_INV0, PTF_R0, PTF_LO1, PTF_H1, PTF_INV1, PTF_R1, PTF_WIDTH = range(9)
PTI_OFF, PTI_C0, PTI_C1, PTI_N0, PTI_N1, PTI_WIDTH = range(6)
# a cloud's grid (see collision/_cloud.py): floats -- the lower corner of cell 0, the cell
# edge and its inverse, the element centres' bounds, the padded element half size and the
# radius of a ball around a centre that holds its element, the cloud's world rotation
# (row-major) and translation; ints -- cells per axis, offsets into S_CLS and S_CLD, and
# the element kind (E_SPHERE, E_BOX)
CLF_O, CLF_H, CLF_INV, CLF_LO, CLF_HI, CLF_HALF, CLF_RB, CLF_ROT, CLF_T, CLF_WIDTH = (
    0,
    3,
    4,
    5,
    8,
    11,
    12,
    13,
    22,
    25,
)
CLI_NX, CLI_NY, CLI_NZ, CLI_COFF, CLI_DOFF, CLI_KIND, CLI_WIDTH = range(7)
E_SPHERE, E_BOX = 0, 1

# -- slots of the packed model (rows of T) --------------------------------------------
# floats (F)
(
    S_BASE,
    S_JF,
    S_GF,
    S_SO,
    S_SI,
    S_OF,
    S_PVERTS,
    S_PPAR,
    S_PC,
    S_OPOSE,
    S_OPAR,
    S_RG,
    S_RP,
    S_LO,
    S_HI,
    S_RADII,
) = range(16)
# integers (I)
(
    S_GIDX,
    S_JI,
    S_GI,
    S_STARTS,
    S_PAIRS,
    S_PSTART,
    S_PK,
    S_PV,
    S_OPK,
    S_PAIRWITH,
    S_NLINKS,
) = range(16, 27)
# booleans (B)
S_SKIP, S_ANGLE = 27, 28
# scratch: floats (in F since the kernel restructure; SF before), booleans (in B; SB)
S_QTS0 = 29
S_WACT, S_PACT, S_WC0, S_PC0 = 30, 31, 32, 33
# slots added by the kernel restructure (the numbers above are unchanged): the
# scratch of one state evaluation, so that no entry point allocates
# floats (F)
(
    S_FULL,
    S_LINKS,
    S_TM,
    S_POSE,
    S_GC,
    S_OC,
    S_IC,
    S_PCW,
    S_WGAP,
    S_WEND,
    S_PGAP,
    S_PEND,
    S_DG,
    S_DP,
    S_Q,
    S_GW,
) = range(34, 50)
# integers (I)
S_WLEV, S_PLEV, S_WST, S_PST, S_COUNTS = range(50, 55)
# booleans (B): placed flags; every pair active (classify, check_state)
S_PLACED, S_WALL, S_PALL = range(55, 58)
# floats (F): the convex parts' vertices as rows x, y, z (3, V), for the support loop
S_PVT = 58
# floats (F): GJK's last direction per (part, obstacle) and per (part, part) pair
S_GD = 59
# self-pair gap tables (see :mod:`._pairtable`): floats (F) -- every table's values
# back to back (PT), per pair the grid (PTF, (P, PTF_WIDTH)); integers (I) -- per pair
# (offset into PT or -1: no table, first column, second column or -1, n0, n1) (PTI)
S_PT, S_PTF, S_PTI = 60, 61, 62
# point clouds and octomaps (one world row each): floats (F) -- per cloud its grid and
# pose (CLF), every element centre in its cloud's frame, sorted by cell (CLE, (E, 3)),
# per cell the distance to the nearest occupied cell (CLD); integers (I) -- per cloud
# (CLI), per cell the first element (CLS: global indices into CLE, one more per cloud);
# scratch: an element's world pose and parameters for GJK, and a shape-to-cloud transform
# and back (CLPOSE (3, 16), CLPAR (1, 3))
S_CLF, S_CLE, S_CLD, S_CLI, S_CLS, S_CLPOSE, S_CLPAR = range(63, 70)
# integers (I), scratch: the elements a state's GJK could not separate from a robot
# shape, as (shape, row, element) (CLHIT, (CLHIT_CAP, 3)), and how many (CLHITN, (1,):
# more than CLHIT_CAP means the list overflowed)
S_CLHIT, S_CLHITN = 70, 71
CLHIT_CAP = 4096
# the robot shapes' surface covers for clouds (see collision/_surface_cover.py): floats
# (F) -- rows (centre, radius, part, surface point, has point) (SS, (n, 9)); integers (I)
# -- per outer sphere (the rows of S_SO) its range of rows (SSR, (len(SO) + 1,))
S_SS, S_SSR = 72, 73
# booleans (B), scratch: the surface spheres (then the middle spheres) an element comes
# within FREE_MARGIN of
S_SSM = 74
# the middle spheres of the surface covers: floats (SM, (w, 4): centre, radius), and per
# outer sphere its range of them (ints, SMR, (len(SO) + 1,)); S_SSR is then per middle
# sphere
S_SM, S_SMR = 75, 76
# a mesh's surface spheres' triangle pieces: floats (SP, (t, 13): three vertices, then
# a ball holding them (centre, radius), shape frame), per surface sphere its range of
# them (ints, SPR, (len(SS) + 1,))
S_SP, S_SPR = 77, 78
N_SLOTS = 79
#: The slot table ``T`` itself is the first ``4 * N_SLOTS`` entries of ``I``.
T_SIZE = 4 * N_SLOTS
