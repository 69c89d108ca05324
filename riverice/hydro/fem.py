"""Two-dimensional finite-element shallow-water model with an ice layer (paper §2.2, §3).

Unknowns at the nodes of a P1 triangle mesh: the surface elevation eta (m) and the
lower-layer unit discharge q_l = (qx, qy) (m^2/s). Time stepping is the lumped-mass
leapfrog scheme the paper names (Connor & Brebbia): with every spatial term written
as a lumped Galerkin nodal value,

    X^(n+1) = X^(n-1) + 2 dt R(X^n, X^(n-1)),

with these choices (each documented and tested):

Continuity (eq. 11; eq. 13 where the ice is grounded)
    s dH/dt = -div(q_l + q_i + q_s) + S_stab,   H = eta - z_b,
    s = 1 for floating ice or open water, s = 1 - N for grounded ice (eq. 12/13 with N
    fixed during a water step; the change of the ice cover between two coupling
    steps, the right-hand sides d(N t')/dt and d(NH)/dt of eqs. 11 and 13, is applied
    at the coupling step so that the water volume H - N Delta H is conserved exactly).
    q_i = V Delta H (1 - N) (eq. 8) and q_l are nodal (P1) fields, their divergence is
    the lumped Galerkin one; the seepage q_s = lambda sqrt(J) Delta H (eq. 9) is
    constant on each triangle (it depends on grad eta) and enters in weak form.
Momentum (eqs. 14-15 with the corrected T_jk)
    dq/dt = -div(q q / H') - g H' grad(eta) - tau_b/rho - tau_s/rho
    + div(eps (grad q + grad q^T)) + S_stab,
    with H' = H - t' (eq. 10) the lower-layer depth, eps the kinematic eddy viscosity
    (m^2/s; the paper's eps^w / rho), and the composite bed/ice friction of
    :mod:`riverice.hydro.friction`. Where the ice is grounded q_l = 0 (eq. 12); a
    node whose ice reaches the bed (H' below ``min_depth``) counts as grounded.
Time levels
    advection, pressure and the ice-carried flux at level n (centred); friction
    semi-implicit, q^(n+1) (1 + 2 dt (k_b + k_s)) = ... with k from level n, so
    strong friction cannot destabilise the scheme; the diffusive terms (eddy
    viscosity, seepage, stabilisation) at level n-1 (leapfrog is unconditionally
    unstable for centred diffusion; lagged, they are a forward step over 2 dt).
Computational mode
    The leapfrog's spurious 2 dt mode is damped with the Robert-Asselin-Williams (RAW)
    filter: d = nu/2 (X^(n-1) - 2 X^n + X^(n+1)); X^n += alpha d;
    X^(n+1) -= (1 - alpha) d (nu = ``robert_coefficient``, alpha = ``raw_alpha``; alpha = 1
    is the classical Robert-Asselin filter). It also damps the physical mode slightly:
    the seiche case measures the amplitude loss per period (below 1e-4 with RAW at 40
    cells per wavelength; about 1e-3 with the classical filter, alpha = 1).
P1-P1 spurious modes
    The lumped nodal gradient of an equal-order P1 eta cannot see a "checkerboard" eta
    (a field symmetric about every node has zero nodal gradient), nor can the lumped
    divergence see the matching q modes. They are damped by orthogonal-projection
    stabilisation: a diffusion of eta and q that acts only on the part of the element
    gradient that the nodal projection misses, with diffusivity
    kappa_e = ``stabilisation`` * h_e sqrt(g H_e). It vanishes for linear fields
    (hence for the lake at rest and for uniform flow) and is consistent, O(h^2).
Time-step limit
    dt <= 1 / (1/dt_wave + 1/dt_diff), dt_wave = Cr * min_e h_e / (|u| + sqrt(g H'))_e with
    h_e the smallest altitude of triangle e and Cr = ``courant`` in (0, 1] (default 0.5;
    a noisy seiche on a structured mesh stayed stable with Cr raised to 3, where the
    diffusive part of the combined limit binds, so the default has a wide margin),
    dt_diff = 1 / max_i lambda_i with lambda_i the Gershgorin bound of the lagged
    diffusion operators (eddy viscosity + stabilisation + seepage / s, the seepage
    diffusivity lambda Delta H / sqrt(J) taken from the current slope J, floored at J_0).
    The limit is re-evaluated every ``limit_interval`` steps; the automatic step keeps a
    10 % margin below it.
Boundary conditions
    inflow: a discharge Q(t) (constant, callable or (times, values) hydrograph),
    distributed across the section by the unit conveyance K = H'^(5/3)/S^(2/3)
    (``friction.unit_conveyance``), imposed on q at the inflow nodes along the inward
    normal; at grounded inflow nodes it enters the continuity equation as a boundary
    flux instead. outflow: a stage eta(t) imposed at the outflow nodes. wall: no normal
    flow (q.n = 0 at wall nodes, q = 0 at corners between walls). Both open boundaries
    are strict (reflecting) conditions; transients leave through the damping of the RAW
    filter, the stabilisation and friction (a characteristic, absorbing variant was tried
    and dropped: imposed explicitly it feeds a centred damping term into the leapfrog
    and is unstable; an implicit version is future work).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import config as numba_config

from riverice.constants import GRAVITY, RHO_ICE, RHO_WATER
from riverice.hydro import fem_kernels
from riverice.hydro.base import HYDRODYNAMICS, Hydrodynamics, WaterSample
from riverice.hydro.boundary import as_time_function
from riverice.hydro.coupling import PointSampler, ice_cover_from_parcels
from riverice.hydro.fem_kernels import (
    RING_WIDTH,
    finish_step,
    leapfrog_step,
    slp_vectoriser,
    stability_rates,
    wavefront_schedule,
)
from riverice.hydro.friction import friction_coefficients, unit_conveyance
from riverice.hydro.ice_layer import (
    SEEPAGE_COEFFICIENT,
    IceCover,
    ice_carried_discharge,
    ice_layer_thickness,
    seepage_discharge,
    water_storage,
)
from riverice.hydro.mesh import TriangleMesh
from riverice.hydro.operators import MeshOperators
from riverice.parcels import Parcels
from riverice.validation import check_choice, check_finite_array, check_positive, check_range


class NegativeDepthError(RuntimeError):
    """The depth turned negative (or non-finite) during a run; the model keeps its last good state.

    Attributes
    ----------
    node : int
        The first offending node.
    time : float
        Model time of the rejected step, s.
    depth, eta, bed : float
        The rejected values at that node, m.
    """

    def __init__(self, node: int, time: float, depth: float, eta: float, bed: float, xy) -> None:
        self.node, self.time, self.depth, self.eta, self.bed = node, time, depth, eta, bed
        super().__init__(
            f"depth at node {node} (x, y = {xy[0]:.6g}, {xy[1]:.6g} m) would become {depth!r} m "
            f"at t = {time:.6g} s (eta = {eta!r} m, bed = {bed!r} m); wetting and drying is not "
            "supported. The model keeps the last good state (t = "
            f"{time:.6g} s minus one step)."
        )


@dataclass
class _Boundary:
    inflow: np.ndarray
    inflow_normal: np.ndarray
    inflow_length: np.ndarray
    outflow: np.ndarray
    outflow_normal: np.ndarray
    outflow_length: np.ndarray
    wall: np.ndarray
    wall_normal: np.ndarray
    corner: np.ndarray
    #: For each mesh node its index in ``wall``, -1 for nodes that are not wall nodes.
    wall_slot: np.ndarray
    #: The outflow edges: their triangles, outward normals and lengths.
    outflow_edges: tuple[np.ndarray, np.ndarray, np.ndarray]


#: Ring rows (of RING_WIDTH doubles, 256 B) above which the compiled step warns that the
#: mesh numbering's bandwidth keeps its work values out of cache (16384 rows: 4 MB).
RING_ROWS_IN_CACHE = 2**14


@dataclass
class _CompiledArrays:
    """Mesh data, schedule and preallocated work arrays of the compiled step (:mod:`.fem_kernels`).

    The triangles are in the order of the wavefront schedule (sorted by their largest
    vertex), one row of geometry per triangle; node indices are uint32 (numba emits no
    negative-index wraparound for unsigned indices).
    """

    triangles: np.ndarray  # (m, 3) uint32 node indices, in the schedule's order
    geometry: np.ndarray  # (m, 8): grad phi_0..2 (x, y), A_e, sqrt(2 A_e)
    min_altitude: np.ndarray  # (m,) in the same order
    row_start: np.ndarray  # (n + 1,) uint32 CSR rows of the lumped nodal gradient
    columns: np.ndarray  # (nnz,) uint32 its column indices
    nodal_gradient: np.ndarray  # (nnz, 2) its x, y weights, 1/m
    inv_nodal_area: np.ndarray  # (n,) 1 / A_i
    schedule: dict  # wavefront_schedule(): block, pre_end, upd_end, tri_start
    ring: np.ndarray  # (ring_size * RING_WIDTH,) per-node work values of a step
    work: np.ndarray  # (5, n) scratch of the stability limit
    source: np.ndarray  # (n,) continuity source, zero but at grounded inflow nodes
    grounded_new: np.ndarray  # (n,) bool
    boundary_nodes: np.ndarray  # the wall, inflow and outflow nodes, each once
    on_boundary: np.ndarray  # (n,) bool, True at boundary_nodes
    manning_bed: np.ndarray | None = None  # the array manning_bed_15 was computed from
    manning_bed_15: np.ndarray | None = None  # n_b^(3/2)

    @classmethod
    def build(
        cls, mesh: TriangleMesh, h_element: np.ndarray, boundary: _Boundary, block: int = 0
    ) -> _CompiledArrays:
        """Pack the mesh geometry per triangle, schedule the step and allocate the work arrays.

        ``block``: nodes per block of the wavefront (0: ``fem_kernels.WAVEFRONT_BLOCK``).
        """
        n, m = mesh.n_nodes, mesh.n_triangles
        if n >= 2**32:
            raise ValueError(f"the compiled path indexes nodes by uint32; the mesh has {n} nodes")
        # the lumped nodal gradient (1/A_i) sum_e (A_e/3) grad phi_j, x and y on one pattern
        rows = np.repeat(mesh.triangles, 3, axis=1).ravel()
        cols = np.tile(mesh.triangles, (1, 3)).ravel()
        weight = np.repeat(mesh.area / 3.0, 9) / mesh.nodal_area[rows]
        grad = np.tile(mesh.grad_phi, (1, 3, 1)).reshape(-1, 2)
        both = sp.csr_matrix(  # x + i y: one sparsity pattern for both components
            (weight * (grad[:, 0] + 1j * grad[:, 1]), (rows, cols)), shape=(n, n)
        )
        both.sort_indices()
        schedule = wavefront_schedule(
            both.indptr, both.indices, mesh.triangles, block or fem_kernels.WAVEFRONT_BLOCK
        )
        order = schedule.pop("order")
        if schedule["ring_size"] > RING_ROWS_IN_CACHE:
            warnings.warn(
                f"the mesh's node numbering has bandwidth {mesh.bandwidth()} (of {n} nodes): "
                f"the compiled step's work ring needs {schedule['ring_size']} node rows and "
                "leaves the cache, so the step runs several times slower; renumber the mesh "
                "first (mesh, order = mesh.renumbered(), reverse Cuthill-McKee)",
                stacklevel=4,
            )
        geometry = np.empty((m, 8))
        geometry[:, :6] = mesh.grad_phi.reshape(m, 6)[order]
        geometry[:, 6] = mesh.area[order]
        geometry[:, 7] = h_element[order]
        boundary_nodes = np.union1d(np.union1d(boundary.wall, boundary.inflow), boundary.outflow)
        on_boundary = np.zeros(n, dtype=np.bool_)
        on_boundary[boundary_nodes] = True
        return cls(
            triangles=np.ascontiguousarray(mesh.triangles[order], dtype=np.uint32),
            geometry=geometry,
            min_altitude=np.ascontiguousarray(mesh.min_altitude[order]),
            row_start=both.indptr.astype(np.uint32),
            columns=both.indices.astype(np.uint32),
            nodal_gradient=np.column_stack([both.data.real, both.data.imag]),
            inv_nodal_area=1.0 / mesh.nodal_area,
            schedule=schedule,
            ring=np.zeros(schedule.pop("ring_size") * RING_WIDTH),
            work=np.empty((5, n)),
            source=np.zeros(n),
            grounded_new=np.zeros(n, dtype=np.bool_),
            boundary_nodes=boundary_nodes.astype(np.int64),
            on_boundary=on_boundary,
        )


def _per_node(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` broadcast to ``shape`` (a copy), or a ValueError naming ``name``."""
    a = np.asarray(value, np.float64)
    try:
        return np.broadcast_to(a, shape).copy()
    except ValueError:
        raise ValueError(f"{name} has shape {a.shape}; allowed: a scalar or shape {shape} "
                         "(one value per mesh node)") from None


@HYDRODYNAMICS.register("finite-element")
class FiniteElementShallowWater(Hydrodynamics):
    """Lumped-mass leapfrog P1 finite-element shallow water with an ice layer (see module).

    Parameters
    ----------
    mesh : TriangleMesh
        The mesh with bed elevation and tagged boundary.
    initial_stage : float or array_like (n,)
        Initial surface elevation eta, m. The initial depth eta - z_b must be > 0.
    initial_discharge : array_like (n, 2) or (2,), optional
        Initial lower-layer unit discharge q_l, m^2/s (default 0).
    inflow_discharge : float, callable or (times, values), optional
        Total discharge Q(t) through the inflow boundary, m^3/s. Required if the mesh
        has inflow edges.
    outflow_stage : float, callable or (times, values), optional
        Surface elevation at the outflow boundary, m. Required if the mesh has outflow
        edges.
    manning_bed : float or array_like (n,)
        Manning coefficient of the bed n_b, s/m^(1/3). The model keeps a read-only
        copy (attribute ``manning_bed``); assign a new array to change it.
    manning_ice : float
        Manning coefficient of the ice underside n_i, s/m^(1/3) (Table I: 0.02-0.06).
    eddy_viscosity : float
        Kinematic eddy viscosity eps, m^2/s (>= 0).
    seepage_coefficient : float
        lambda of eq. 9, m/s.
    seepage_gradient_floor : float
        J_0 of :func:`riverice.hydro.ice_layer.seepage_discharge`.
    ice_cover : IceCover, optional
        Initial ice on the nodes (default: open water).
    courant : float
        Courant number of the wave time-step limit, in (0, 1].
    time_step : float, optional
        A fixed time step, s; rejected (ValueError) whenever it exceeds the stability
        limit. Default: the stability limit, re-evaluated as the flow changes.
    robert_coefficient, raw_alpha : float
        RAW filter nu in [0, 1) and alpha in [0.5, 1].
    stabilisation : float
        Coefficient of the P1-P1 projection stabilisation (dimensionless, >= 0).
    min_depth : float
        Lower-layer depth below which floating ice counts as grounded, m.
    max_concentration : float
        Cap on the concentration interpolated from parcels.
    backend : {"numba", "numpy"}, optional
        The step fused into compiled kernels on preallocated arrays
        (:mod:`riverice.hydro.fem_kernels`, the default) or the readable reference
        (sparse matrices and whole-array numpy); both give the same numbers to round-off
        (tested). With ``NUMBA_DISABLE_JIT=1`` the default is "numpy".

    Raises
    ------
    ValueError
        On a negative or zero initial depth (naming the node), inflow edges without an
        outflow edge (the level would rise without bound), missing boundary data, or a
        parameter out of range.
    """

    def __init__(
        self,
        mesh: TriangleMesh,
        initial_stage,
        *,
        initial_discharge=None,
        inflow_discharge=None,
        outflow_stage=None,
        manning_bed=0.03,
        manning_ice: float = 0.03,
        eddy_viscosity: float = 0.0,
        seepage_coefficient: float = SEEPAGE_COEFFICIENT,
        seepage_gradient_floor: float = 1e-5,
        ice_cover: IceCover | None = None,
        courant: float = 0.5,
        time_step: float | None = None,
        robert_coefficient: float = 0.05,
        raw_alpha: float = 0.53,
        stabilisation: float = 0.25,
        min_depth: float = 1e-3,
        max_concentration: float = 0.6,
        backend: str | None = None,
    ) -> None:
        if not isinstance(mesh, TriangleMesh):
            raise ValueError(f"mesh must be a TriangleMesh, got {type(mesh).__name__}")
        self.mesh = mesh
        self.ops = MeshOperators(mesh)
        self.sampler = PointSampler(mesh)
        n = mesh.n_nodes
        manning_bed = np.broadcast_to(np.asarray(manning_bed, np.float64), (n,)).copy()
        if not np.all(np.isfinite(manning_bed) & (manning_bed >= 0)):
            k = int(np.argmax(~(np.isfinite(manning_bed) & (manning_bed >= 0))))
            raise ValueError(f"manning_bed[{k}] = {manning_bed[k]!r}; must be finite and >= 0")
        manning_bed.setflags(write=False)  # the compiled path keeps n_b^(3/2) of it
        self.manning_bed = manning_bed
        self.manning_ice = check_positive("manning_ice", manning_ice, allow_zero=True)
        self.eddy_viscosity = check_positive("eddy_viscosity", eddy_viscosity, allow_zero=True)
        self.seepage_coefficient = check_positive(
            "seepage_coefficient", seepage_coefficient, allow_zero=True
        )
        self.seepage_gradient_floor = check_positive(
            "seepage_gradient_floor", seepage_gradient_floor
        )
        self.courant = check_range("courant", courant, 0.0, 1.0, low_open=True)
        self.robert_coefficient = check_range(
            "robert_coefficient", robert_coefficient, 0.0, 1.0, high_open=True
        )
        self.raw_alpha = check_range("raw_alpha", raw_alpha, 0.5, 1.0)
        self.stabilisation = check_positive("stabilisation", stabilisation, allow_zero=True)
        self.min_depth = check_positive("min_depth", min_depth)
        self.max_concentration = check_range("max_concentration", max_concentration, 0.0, 0.999)
        self.fixed_time_step = None if time_step is None else check_positive("time_step", time_step)
        self._h_element = np.sqrt(2.0 * mesh.area)
        if backend is None:
            backend = "numpy" if numba_config.DISABLE_JIT else "numba"
        self.backend = check_choice("backend", backend, ("numba", "numpy"))

        self._setup_boundaries(inflow_discharge, outflow_stage)
        eta = _per_node("initial_stage", initial_stage, (n,))
        depth = eta - mesh.bed
        bad = ~(np.isfinite(depth) & (depth > 0))
        if bad.any():
            k = int(np.argmax(bad))
            raise ValueError(
                f"initial depth at node {k} (x, y = {mesh.nodes[k].tolist()}) is {depth[k]!r} m "
                f"(initial_stage {eta[k]!r} m, bed {mesh.bed[k]!r} m); it must be > 0 "
                "everywhere (no wetting and drying)"
            )
        if initial_discharge is None:
            q = np.zeros((n, 2))
        else:
            q = _per_node("initial_discharge", initial_discharge, (n, 2))
            check_finite_array("initial_discharge", q)
        self.ice = IceCover.open_water(n) if ice_cover is None else ice_cover
        self.ice.validate(n)
        self.time = 0.0
        self.steps = 0
        self._eta = eta
        self._qx, self._qy = q[:, 0].copy(), q[:, 1].copy()
        self._prev: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._limit: float | None = None
        #: Steps between re-evaluations of the stability limit (dt keeps a 10 % margin).
        self.limit_interval = 10
        self._limit_step = -1
        self._dt_prev: float | None = None
        self.last_rate = np.inf
        self._free_arrays: list[np.ndarray] = []  # recycled time levels (compiled path)
        self._apply_boundaries(self._eta, self._qx, self._qy, self.time, self._ice_state(self._eta))
        self.initial_volume = self.volume()
        self.net_inflow_volume = 0.0
        if self.fixed_time_step is not None:
            limit = self.stable_time_step()
            if self.fixed_time_step > limit * (1.0 + 1e-9):
                raise ValueError(
                    f"time_step = {self.fixed_time_step!r} s is above the stability limit "
                    f"{limit!r} s of the initial state (Courant number {self.courant} on the "
                    "smallest element, plus the diffusive limit); allowed: (0, "
                    f"{limit:.6g}] s, or None for the automatic step")

    # ----------------------------------------------------------------- set-up
    def _setup_boundaries(self, inflow_discharge, outflow_stage) -> None:
        mesh = self.mesh
        tags = set(mesh.edge_tags.tolist())
        if "inflow" in tags and "outflow" not in tags:
            raise ValueError(
                "boundary tags are ill-posed: the mesh has inflow edges but no outflow edge, "
                "so the water level would rise without bound; tag at least one edge 'outflow'"
            )
        self.inflow_discharge = as_time_function("inflow_discharge", inflow_discharge)
        self.outflow_stage = as_time_function("outflow_stage", outflow_stage)
        if "inflow" in tags and self.inflow_discharge is None:
            raise ValueError("the mesh has inflow edges: give inflow_discharge (m^3/s)")
        if "outflow" in tags and self.outflow_stage is None:
            raise ValueError("the mesh has outflow edges: give outflow_stage (m)")
        if "inflow" not in tags and inflow_discharge is not None:
            raise ValueError("inflow_discharge is given but no boundary edge is tagged 'inflow'")
        if "outflow" not in tags and outflow_stage is not None:
            raise ValueError("outflow_stage is given but no boundary edge is tagged 'outflow'")
        inflow = mesh.nodes_tagged("inflow")
        outflow = mesh.nodes_tagged("outflow")
        both = np.intersect1d(inflow, outflow)
        if both.size:
            raise ValueError(
                f"node {int(both[0])} lies on both an inflow and an outflow edge; separate them "
                "by at least one wall edge"
            )
        wall = np.setdiff1d(mesh.nodes_tagged("wall"), inflow)
        wall_normal = mesh.boundary_node_normal("wall")[wall]
        # a corner between walls: the adjacent wall edges' normals differ by > 30 degrees
        e = mesh.boundary_edges[mesh.edge_tags == "wall"]
        en = mesh.edge_normal[mesh.edge_tags == "wall"]
        min_cos = np.ones(mesh.n_nodes)
        nodal = mesh.boundary_node_normal("wall")
        for col in range(2):
            cosang = np.einsum("ij,ij->i", en, nodal[e[:, col]])
            np.minimum.at(min_cos, e[:, col], cosang)
        corner = min_cos[wall] < np.cos(np.radians(30.0))
        wall_slot = np.full(mesh.n_nodes, -1, dtype=np.int64)
        wall_slot[wall] = np.arange(wall.size)
        self.boundary = _Boundary(
            inflow=inflow,
            inflow_normal=mesh.boundary_node_normal("inflow")[inflow],
            inflow_length=mesh.boundary_node_length("inflow")[inflow],
            outflow=outflow,
            outflow_normal=mesh.boundary_node_normal("outflow")[outflow],
            outflow_length=mesh.boundary_node_length("outflow")[outflow],
            wall=wall,
            wall_normal=np.ascontiguousarray(wall_normal),
            corner=corner,
            wall_slot=wall_slot,
            outflow_edges=(
                mesh.boundary_triangle[mesh.edge_tags == "outflow"],
                mesh.edge_normal[mesh.edge_tags == "outflow"],
                mesh.edge_length[mesh.edge_tags == "outflow"],
            ),
        )

    # ----------------------------------------------------------------- ice state
    def _ice_state(self, eta: np.ndarray, nodes: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Depth H, layer Delta H, lower-layer depth H', storage s and grounded flag.

        With ``nodes`` (an index array) the state of those nodes only, from the full ``eta``.
        """
        ice = self.ice
        if nodes is not None:
            depth = eta[nodes] - self.mesh.bed[nodes]
            thickness, grounded_ice = ice.thickness[nodes], ice.grounded[nodes]
            if not (thickness.any() or grounded_ice.any()):
                # open water at these nodes (the boundary nodes, every step): the same values
                # with fewer numpy calls (Delta H = min(0, H) = 0 for the H > 0 of a valid state)
                k = depth.size
                return {
                    "depth": depth,
                    "layer": np.zeros(k),
                    "lower": depth,
                    "storage": np.ones(k),
                    "grounded": np.zeros(k, dtype=bool),
                }
            tsub = RHO_ICE * thickness / RHO_WATER  # submerged_thickness(), eq. 10
            concentration = ice.concentration[nodes]
        else:
            depth = eta - self.mesh.bed
            if not (ice.thickness.any() or ice.grounded.any()):
                # open water (the common case): the same values without the temporaries
                zeros, ones, false = self._open_water_constants()
                return {
                    "depth": depth,
                    "layer": zeros,
                    "lower": depth,
                    "storage": ones,
                    "grounded": false,
                }
            tsub = ice.submerged_thickness()
            grounded_ice, concentration = ice.grounded, ice.concentration
        grounded = grounded_ice | ((tsub > 0) & (depth - tsub < self.min_depth))
        layer = ice_layer_thickness(depth, tsub, grounded)
        lower = np.where(grounded, 0.0, depth - layer)
        storage = np.where(grounded, 1.0 - concentration, 1.0)
        return {
            "depth": depth,
            "layer": layer,
            "lower": lower,
            "storage": storage,
            "grounded": grounded,
        }

    @staticmethod
    def _subset(st: dict[str, np.ndarray], nodes: np.ndarray) -> dict[str, np.ndarray]:
        """The ice-layer state ``st`` of all nodes restricted to ``nodes``."""
        return {key: value[nodes] for key, value in st.items()}

    def _open_water_constants(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Read-only Delta H = 0, s = 1 and grounded = False arrays of the open-water state."""
        if getattr(self, "_open_constants", None) is None:
            n = self.mesh.n_nodes
            arrays = (np.zeros(n), np.ones(n), np.zeros(n, dtype=bool))
            for a in arrays:
                a.setflags(write=False)
            self._open_constants = arrays
        return self._open_constants

    def set_ice_cover(self, ice: IceCover) -> None:
        """Replace the ice on the nodes, conserving the water volume H - N Delta H per node.

        This is the coupling step's treatment of the right-hand sides of eqs. 11 and 13:
        the depth at each node is changed so that the water storage is unchanged
        (floating: H_new = W + N t'_new; grounded: H_new = W / (1 - N_new)).
        """
        ice.validate(self.mesh.n_nodes)
        levels = [(self._eta,)] if self._prev is None else [(self._eta,), (self._prev[0],)]
        new_levels = []
        for (eta,) in levels:
            old = self._ice_state(eta)
            storage = water_storage(old["depth"], self.ice.concentration, old["layer"])
            tsub = ice.submerged_thickness()
            grounded = ice.grounded | (
                (tsub > 0) & (storage + ice.concentration * tsub - tsub < self.min_depth)
            )
            depth = np.where(
                grounded, storage / (1.0 - ice.concentration), storage + ice.concentration * tsub
            )
            new_levels.append(depth + self.mesh.bed)
        self.ice = ice
        self._eta = new_levels[0]
        if self._prev is not None:
            self._prev = (new_levels[1], self._prev[1], self._prev[2])

    # ----------------------------------------------------------------- boundaries
    def _inflow_targets(self, t: float, st: dict[str, np.ndarray]) -> np.ndarray:
        """Inward unit discharge at each inflow node distributing Q(t) by conveyance, m^2/s.

        ``st`` is the ice-layer state of the inflow nodes (``_ice_state(eta, inflow)``).

        The conveyance uses the depths under the section's mean water level (a level
        surface across the section), not the local eta: with the local level, a rise of
        eta at one node raised its share of the inflow, which raised eta further (a
        positive feedback found unstable on fine meshes of a meandering reach).
        """
        b = self.boundary
        if b.inflow.size == 0:
            return np.zeros(0)
        i = b.inflow
        length = b.inflow_length.sum()
        level = float((st["depth"] * b.inflow_length).sum() / length)
        level += float((self.mesh.bed[i] * b.inflow_length).sum() / length)
        section = np.maximum(level - self.mesh.bed[i], self.min_depth)
        below_ice = section - (st["depth"] - st["lower"])
        depth = np.where(st["grounded"], section, np.maximum(below_ice, self.min_depth))
        k = unit_conveyance(depth, self.manning_bed[i], self.manning_ice, self.ice.concentration[i])
        return self.inflow_discharge(t) * k / (k * b.inflow_length).sum()

    def _ice_flux(self, st, nodes: np.ndarray | None = None) -> np.ndarray:
        """q_i = V Delta H (1 - N) (eq. 8) with no flow through walls (n, 2), m^2/s.

        With ``nodes``, q_i at those nodes only (``st`` then is their state).
        """
        velocity, concentration = self.ice.velocity, self.ice.concentration
        if nodes is not None:
            velocity, concentration = velocity[nodes], concentration[nodes]
        if not velocity.any():
            return np.zeros((len(st["layer"]), 2))
        qi = ice_carried_discharge(velocity, st["layer"], concentration)
        if not qi.any():
            return qi
        b = self.boundary
        if b.wall.size:
            slot = b.wall_slot if nodes is None else b.wall_slot[nodes]
            at_wall = np.flatnonzero(slot >= 0)
            k = slot[at_wall]
            normal = b.wall_normal[k]
            qn = qi[at_wall, 0] * normal[:, 0] + qi[at_wall, 1] * normal[:, 1]
            qi[at_wall] -= qn[:, None] * normal
            qi[at_wall[b.corner[k]]] = 0.0
        return qi

    def _apply_boundaries(self, eta, qx, qy, t, st, q_target=None) -> np.ndarray:
        """Impose the wall, outflow-stage, inflow-discharge and grounded conditions in place.

        Returns the inflow unit-discharge targets used (for reuse within a step).
        """
        b = self.boundary
        # walls: remove the normal component, zero at corners
        if b.wall.size:
            w = b.wall
            qn = qx[w] * b.wall_normal[:, 0] + qy[w] * b.wall_normal[:, 1]
            qx[w] -= qn * b.wall_normal[:, 0]
            qy[w] -= qn * b.wall_normal[:, 1]
            qx[w[b.corner]] = 0.0
            qy[w[b.corner]] = 0.0
        if b.outflow.size:
            o = b.outflow
            eta[o] = self.outflow_stage(t)
        if b.inflow.size:
            i = b.inflow
            q_in = self._inflow_targets(t, self._subset(st, i)) if q_target is None else q_target
            q_target = q_in
            floating = ~st["grounded"][i]
            qx[i] = np.where(floating, -q_in * b.inflow_normal[:, 0], 0.0)
            qy[i] = np.where(floating, -q_in * b.inflow_normal[:, 1], 0.0)
        g = st["grounded"]
        if g.any():
            qx[g] = 0.0
            qy[g] = 0.0
        return q_target

    # ----------------------------------------------------------------- rates
    def _element_diffusivity(self, st) -> tuple[np.ndarray, np.ndarray]:
        """Stabilisation diffusivity kappa_e and seepage diffusivity per element, m^2/s."""
        mean = self.ops.element_mean @ np.column_stack([st["depth"], st["layer"]])
        kappa = (
            self.stabilisation * self._h_element * np.sqrt(GRAVITY * np.maximum(mean[:, 0], 0.0))
        )
        return kappa, mean[:, 1]

    def _spatial_terms_numpy(self, eta, fx, fy, qx, qy, inv, lag, st_l):
        """Reference (sparse-matrix) path of the spatial terms; see :mod:`.fem_kernels`.

        Returns ``nodal`` (n, 5): d(eta)/dx, d(eta)/dy, div(q_l + q_i), advection x, y;
        and ``diffusive`` (n, 3): the lagged weak-form terms of the three equations.
        """
        ops, n, m = self.ops, self.mesh.n_nodes, self.mesh.n_triangles
        fields = np.column_stack([eta, fx, fy, qx * qx * inv, qx * qy * inv, qy * qy * inv])
        g = ops.nodal_grad @ fields  # (2n, 6): rows :n d/dx, n: d/dy
        nodal = np.column_stack(
            [g[:n, 0], g[n:, 0], g[:n, 1] + g[n:, 2], g[:n, 3] + g[n:, 4], g[:n, 4] + g[n:, 5]]
        )
        eta_l, qx_l, qy_l = lag
        kappa, layer_e = self._element_diffusivity(st_l)
        lagged = np.column_stack([eta_l, qx_l, qy_l])
        ge = ops.grad @ lagged  # (2m, 3) element gradients
        fe = ops.fluctuation(lagged, ge)  # (2m, 3) fluctuating parts
        eps = self.eddy_viscosity
        vec = np.empty((2 * m, 3))
        # continuity: the flux -q_s (seepage, weak form) + the stabilisation flux
        if self.seepage_coefficient > 0 and np.any(layer_e > 0):
            qsx, qsy = seepage_discharge(
                ge[:m, 0], ge[m:, 0], layer_e, self.seepage_coefficient, self.seepage_gradient_floor
            )
        else:
            qsx = qsy = np.zeros(m)
        vec[:m, 0] = kappa * fe[:m, 0] - qsx
        vec[m:, 0] = kappa * fe[m:, 0] - qsy
        # momentum: T_jk = eps (dq_j/dx_k + dq_k/dx_j) (eqs. 14-15, corrected) + stabilisation
        txy = eps * (ge[m:, 1] + ge[:m, 2])
        vec[:m, 1] = 2.0 * eps * ge[:m, 1] + kappa * fe[:m, 1]
        vec[m:, 1] = txy + kappa * fe[m:, 1]
        vec[:m, 2] = txy + kappa * fe[:m, 2]
        vec[m:, 2] = 2.0 * eps * ge[m:, 2] + kappa * fe[m:, 2]
        return nodal, ops.weak_div @ vec

    def _rates(self, eta, qx, qy, lag):
        """Tendencies at level n (centred terms) with the diffusive terms at ``lag`` (n-1).

        The reference (numpy) path. Returns (deta_dt, rx, ry, k_total, state) with the
        momentum update q^(n+1) = (q^(n-1) + 2 dt r) / (1 + 2 dt k_total) and the
        ice-layer state of ``eta``.
        """
        st = self._ice_state(eta)
        lower = st["lower"]
        safe = np.maximum(lower, self.min_depth)
        qi = self._ice_flux(st)
        fx, fy = qx + qi[:, 0], qy + qi[:, 1]
        inv = 1.0 / safe
        st_l = self._ice_state(lag[0])
        nodal, diffusive = self._spatial_terms_numpy(eta, fx, fy, qx, qy, inv, lag, st_l)
        deta_dx, deta_dy = nodal[:, 0], nodal[:, 1]
        div_flux, adv_x, adv_y = nodal[:, 2], nodal[:, 3], nodal[:, 4]

        deta = (diffusive[:, 0] - div_flux) / st["storage"]

        speed = np.hypot(qx, qy) * inv
        rel = np.hypot(qx * inv - self.ice.velocity[:, 0], qy * inv - self.ice.velocity[:, 1])
        k_b, k_s = friction_coefficients(
            speed, rel, safe, self.manning_bed, self.manning_ice, self.ice.concentration
        )
        pressure = GRAVITY * lower
        rx = -adv_x - pressure * deta_dx + diffusive[:, 1] + k_s * lower * self.ice.velocity[:, 0]
        ry = -adv_y - pressure * deta_dy + diffusive[:, 2] + k_s * lower * self.ice.velocity[:, 1]
        # grounded inflow nodes: the prescribed discharge enters as a boundary flux
        b = self.boundary
        if b.inflow.size and st["grounded"][b.inflow].any():
            idx, extra = self._grounded_inflow_source(self._boundary_state(eta, st))
            deta[idx] += extra
        return deta, rx, ry, k_b + k_s, st

    def _grounded_inflow_source(self, level: dict) -> tuple[np.ndarray, np.ndarray]:
        """Grounded inflow nodes and their boundary flux into continuity, m/s.

        At a grounded inflow node the prescribed discharge enters d(eta)/dt as the
        boundary flux q_in L_i / (A_i s_i) (eq. 13); ``level`` is the
        :meth:`_boundary_state` of level n.
        """
        b = self.boundary
        st_in = level["inflow"]
        q_in = self._level_inflow_targets(level)
        gi = st_in["grounded"]
        idx = b.inflow[gi]
        storage = st_in["storage"][gi]
        return idx, q_in[gi] * b.inflow_length[gi] / (self.mesh.nodal_area[idx] * storage)

    def _boundary_state(self, eta: np.ndarray, state: dict | None = None) -> dict:
        """Ice-layer states of the inflow and outflow nodes of ``eta`` (from ``state`` if given).

        The dict also carries ``eta`` and the full ``state`` (or None) for the seepage
        through the outflow edges, and caches the inflow targets of :meth:`_inflow_targets`
        at the model time (``_level_inflow_targets``), so that a step computes them once.
        """
        b = self.boundary
        if state is None:
            st_in, st_out = self._ice_state(eta, b.inflow), self._ice_state(eta, b.outflow)
        else:
            st_in, st_out = self._subset(state, b.inflow), self._subset(state, b.outflow)
        return {"eta": eta, "state": state, "inflow": st_in, "outflow": st_out}

    def _level_inflow_targets(self, level: dict) -> np.ndarray:
        """The inflow targets at the model time for a :meth:`_boundary_state` (cached in it)."""
        if "targets" not in level:
            level["targets"] = self._inflow_targets(self.time, level["inflow"])
        return level["targets"]

    # ----------------------------------------------------------------- compiled path
    def _compiled(self) -> _CompiledArrays:
        """Arrays of the compiled path, built once (n_b^(3/2) again if ``manning_bed`` changes)."""
        arrays = getattr(self, "_compiled_arrays", None)
        if arrays is None:
            arrays = _CompiledArrays.build(self.mesh, self._h_element, self.boundary)
            self._compiled_arrays = arrays
        if arrays.manning_bed is not self.manning_bed:
            arrays.manning_bed = self.manning_bed
            arrays.manning_bed_15 = np.ascontiguousarray(self.manning_bed**1.5)
        return arrays

    def _ice_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The ice cover as contiguous arrays for the kernels (no copy if already so)."""
        ice = self.ice
        return (
            np.ascontiguousarray(ice.concentration, dtype=np.float64),
            np.ascontiguousarray(ice.thickness, dtype=np.float64),
            np.ascontiguousarray(ice.grounded, dtype=np.bool_),
            np.ascontiguousarray(ice.velocity, dtype=np.float64),
        )

    def _stability_compiled(self) -> tuple[float, float]:
        """(wave time scale h / (|u| + c), s; largest diffusion rate, 1/s) by the kernel."""
        c = self._compiled()
        concentration, thickness, grounded, _velocity = self._ice_arrays()
        with slp_vectoriser():
            return stability_rates(
                c.triangles,
                c.geometry,
                c.inv_nodal_area,
                c.min_altitude,
                self._eta,
                self._qx,
                self._qy,
                self.mesh.bed,
                concentration,
                thickness,
                grounded,
                GRAVITY,
                self.stabilisation,
                self.eddy_viscosity,
                self.seepage_coefficient,
                self.seepage_gradient_floor,
                (RHO_ICE, RHO_WATER),
                self.min_depth,
                c.work,
            )

    def _leapfrog_compiled(self, old, span: float, t_new: float, apply_filter: bool):
        """One step by the compiled kernels (:mod:`.fem_kernels`); see ``_leapfrog_numpy``."""
        c = self._compiled()
        b = self.boundary
        concentration, thickness, grounded, velocity = self._ice_arrays()
        eta, qx, qy = self._eta, self._qx, self._qy
        source = c.source
        idx = None
        level = self._boundary_state(eta)
        if b.inflow.size and level["inflow"]["grounded"].any():
            idx, extra = self._grounded_inflow_source(level)
            source[idx] = extra
        new = (self._take(), self._take(), self._take())
        filtered = (self._take(), self._take(), self._take()) if apply_filter else (eta, qx, qy)
        sch = c.schedule
        with slp_vectoriser():  # compiles with it on the first call
            bad, change = leapfrog_step(
                sch["block"], sch["pre_end"], sch["upd_end"], sch["tri_start"], c.ring,
                c.triangles, c.geometry, c.row_start, c.columns, c.nodal_gradient,
                c.inv_nodal_area, self.mesh.bed,
                eta, qx, qy, old[0], old[1], old[2],
                concentration, thickness, grounded, velocity, b.wall_slot, b.wall_normal, b.corner,
                c.manning_bed_15, self.manning_ice**1.5, source,
                span, self.eddy_viscosity, self.stabilisation, GRAVITY,
                self.seepage_coefficient, self.seepage_gradient_floor, (RHO_ICE, RHO_WATER),
                self.min_depth, c.on_boundary, apply_filter, self.robert_coefficient,
                self.raw_alpha, new[0], new[1], new[2], c.grounded_new,
                filtered[0], filtered[1], filtered[2],
            )  # fmt: skip
        if idx is not None:
            source[idx] = 0.0
        # inflow discharge from the new level (walls, stage and inflow: finish_step)
        if b.inflow.size:
            st_new = self._ice_state(new[0], b.inflow)
            q_in = self._inflow_targets(t_new, st_new)
            floating = ~st_new["grounded"]
            inflow_qx = np.where(floating, -q_in * b.inflow_normal[:, 0], 0.0)
            inflow_qy = np.where(floating, -q_in * b.inflow_normal[:, 1], 0.0)
        else:
            inflow_qx = inflow_qy = np.zeros(0)
        stage = self.outflow_stage(t_new) if b.outflow.size else 0.0
        bad, change = finish_step(
            eta, qx, qy, old[0], old[1], old[2], new[0], new[1], new[2], c.grounded_new,
            filtered[0], filtered[1], filtered[2], apply_filter,
            self.robert_coefficient, self.raw_alpha, self.mesh.bed, c.boundary_nodes,
            b.wall, b.wall_normal, b.corner, b.outflow, float(stage), b.inflow,
            inflow_qx, inflow_qy, bad, change,
        )  # fmt: skip
        if bad >= 0:
            self._release(*new, *(filtered if apply_filter else ()))
        return new, filtered, int(bad), float(change), level

    def _take(self) -> np.ndarray:
        """A free nodal array (n,) for a new time level (recycled, else allocated)."""
        free = self._free_arrays
        return free.pop() if free else np.empty(self.mesh.n_nodes)

    def _release(self, *arrays: np.ndarray) -> None:
        """Return arrays no time level refers to any more to the free list."""
        keep = {id(a) for a in (self._eta, self._qx, self._qy)}
        if self._prev is not None:
            keep.update(id(a) for a in self._prev)
        free = self._free_arrays
        keep.update(id(a) for a in free)
        for a in arrays:
            if id(a) not in keep and len(free) < 12:
                free.append(a)
                keep.add(id(a))

    # ----------------------------------------------------------------- time step
    def stable_time_step(self) -> float:
        """Largest stable leapfrog step for the current state, s (see the module docstring)."""
        if self.backend == "numba":
            wave, rate = self._stability_compiled()
            dt_wave = self.courant * wave
            dt_diff = np.inf if rate <= 0 else 1.0 / rate
            return float(1.0 / (1.0 / dt_wave + 1.0 / dt_diff))
        st = self._ice_state(self._eta)
        ops = self.ops
        safe = np.maximum(st["lower"], self.min_depth)
        speed = np.hypot(self._qx, self._qy) / safe + np.sqrt(GRAVITY * safe)
        speed_e = (speed[self.mesh.triangles]).max(axis=1)
        dt_wave = self.courant * float(np.min(self.mesh.min_altitude / speed_e))
        kappa, layer_e = self._element_diffusivity(st)
        diff = kappa + self.eddy_viscosity
        if self.seepage_coefficient > 0 and np.any(layer_e > 0):
            # seepage diffusivity lambda Delta H / sqrt(J) of the current slope (floored)
            storage_e = st["storage"][self.mesh.triangles].min(axis=1)
            ge = ops.grad @ self._eta
            m = self.mesh.n_triangles
            slope = np.maximum(np.hypot(ge[:m], ge[m:]), self.seepage_gradient_floor)
            diff = diff + self.seepage_coefficient * layer_e / (np.sqrt(slope) * storage_e)
        rate = float(np.max(ops.diffusion_rate(diff)))
        dt_diff = np.inf if rate <= 0 else 1.0 / rate
        return float(1.0 / (1.0 / dt_wave + 1.0 / dt_diff))

    def step(self, dt: float | None = None) -> float:
        """Advance one leapfrog step (the first after a start or a change of dt: forward Euler).

        Parameters
        ----------
        dt : float, optional
            Step, s; default: ``time_step`` or the stability limit.

        Returns
        -------
        float
            The step taken, s.

        Raises
        ------
        ValueError
            If ``dt`` exceeds the stability limit.
        NegativeDepthError
            If the new depth would be <= 0 or non-finite somewhere (state unchanged).
        """
        if dt is None:
            dt = self._auto_time_step()
        self._refresh_limit()
        limit = self._limit
        dt = check_positive("dt", dt)
        if dt > limit * (1.0 + 1e-9):
            given = "time_step" if dt == self.fixed_time_step else "time step dt"
            raise ValueError(
                f"{given} = {dt!r} s is above the stability limit {limit!r} s "
                f"(Courant number {self.courant} on the smallest element, plus the diffusive "
                "limit); reduce dt"
            )
        restart = (
            self._prev is None or self._dt_prev is None or abs(dt - self._dt_prev) > 1e-12 * dt
        )
        eta, qx, qy = self._eta, self._qx, self._qy
        if restart:
            old = (eta, qx, qy)
            span = dt
        else:
            old = self._prev
            span = 2.0 * dt
        t_new = self.time + dt
        apply_filter = not restart and self.robert_coefficient > 0
        leapfrog = self._leapfrog_compiled if self.backend == "numba" else self._leapfrog_numpy
        new, filtered, bad, change, level = leapfrog(old, span, t_new, apply_filter)
        if bad >= 0:
            depth_new = new[0][bad] - self.mesh.bed[bad]
            raise NegativeDepthError(
                bad,
                t_new,
                float(depth_new),
                float(new[0][bad]),
                float(self.mesh.bed[bad]),
                self.mesh.nodes[bad],
            )
        # commit
        self.net_inflow_volume += dt * self._boundary_discharge(qx, qy, level)["net"]
        self.last_rate = change / dt
        previous = self._prev
        self._prev = filtered
        self._eta, self._qx, self._qy = new
        self._dt_prev = dt
        self.time = t_new
        self.steps += 1
        if self.backend == "numba":
            self._release(eta, qx, qy, *(() if previous is None else previous))
        return dt

    def _leapfrog_numpy(self, old, span: float, t_new: float, apply_filter: bool):
        """One step by the reference (numpy) path.

        Returns the new level (eta, qx, qy), the filtered level n that becomes the next
        step's n-1, the first node with a bad new depth (-1 if none), max |eta^(n+1) -
        eta^n| (m) and the :meth:`_boundary_state` of level n.
        """
        eta, qx, qy = self._eta, self._qx, self._qy
        deta, rx, ry, k, st = self._rates(eta, qx, qy, old)
        eta_new = old[0] + span * deta
        denom = 1.0 + span * k
        qx_new = (old[1] + span * rx) / denom
        qy_new = (old[2] + span * ry) / denom
        st_new = self._ice_state(eta_new)
        q_target = self._apply_boundaries(eta_new, qx_new, qy_new, t_new, st_new)
        if apply_filter:
            nu, a = self.robert_coefficient, self.raw_alpha
            filtered = []
            for x_old, x, x_new in zip(old, (eta, qx, qy), (eta_new, qx_new, qy_new), strict=True):
                d = 0.5 * nu * (x_old - 2.0 * x + x_new)
                filtered.append(x + a * d)
                x_new -= (1.0 - a) * d
            self._apply_boundaries(eta_new, qx_new, qy_new, t_new, st_new, q_target)
        else:
            filtered = [eta, qx, qy]
        depth_new = eta_new - self.mesh.bed
        bad = ~(
            np.isfinite(depth_new) & (depth_new > 0) & np.isfinite(qx_new) & np.isfinite(qy_new)
        )
        first_bad = int(np.argmax(bad)) if bad.any() else -1
        change = float(np.max(np.abs(eta_new - eta))) if first_bad < 0 else np.nan
        level = self._boundary_state(eta, st)
        return (eta_new, qx_new, qy_new), tuple(filtered), first_bad, change, level

    def _refresh_limit(self) -> None:
        """Re-evaluate the stability limit every ``limit_interval`` steps (once per step)."""
        due = self.steps % self.limit_interval == 0 and self._limit_step != self.steps
        if self._limit is None or due:
            self._limit = self.stable_time_step()
            self._limit_step = self.steps

    def _auto_time_step(self) -> float:
        """The step ``step()`` would take: the fixed one, else the previous one while it stays
        between half the nominal step and the limit (so the leapfrog is not restarted),
        else the nominal step 0.9 x the limit.

        The lower bound matters: ``run`` splits each interval into equal steps that may be
        shorter than the nominal one; keeping any shorter previous step unconditionally
        ratcheted the step down at every call (bug: sub-steps fell from 1.3 s to 0.02 s
        when the model was advanced by coupling intervals that were not a multiple of it).
        """
        if self.fixed_time_step is not None:
            return self.fixed_time_step
        self._refresh_limit()
        nominal = 0.9 * self._limit
        if self._dt_prev is not None and 0.5 * nominal <= self._dt_prev <= self._limit:
            return self._dt_prev
        return nominal

    def run(self, until: float) -> None:
        """Step to model time ``until`` (s) in equal steps no longer than the automatic one.

        The interval is split into ``ceil(interval / step)`` equal steps, so a call changes
        the step (and restarts the leapfrog) at most once, and repeated calls with the same
        interval keep the same step.
        """
        tol = 1e-12 * max(1.0, abs(until))
        h = None
        while until - self.time > tol:
            remaining = until - self.time
            h_auto = self._auto_time_step()  # also refreshes the stability limit when due
            if h is None or h > self._limit:
                h = remaining / max(1, int(np.ceil(remaining / h_auto * (1.0 - 1e-9))))
            self.step(remaining if remaining <= h * (1.0 + 1e-9) else h)

    # ----------------------------------------------------------------- contract
    def advance(self, dt: float, parcels: Parcels | None = None) -> None:
        """One coupling step: ice cover from the parcels onto the nodes (eq. 16), then
        water steps to ``time + dt`` (see :mod:`riverice.hydro.coupling`)."""
        dt = check_positive("dt", dt)
        if parcels is not None:
            self.set_ice_cover(
                ice_cover_from_parcels(self.mesh, parcels, max_concentration=self.max_concentration)
            )
        self.run(self.time + dt)

    def sample(self, points: np.ndarray, time: float | None = None) -> WaterSample:
        """Lower-layer current, eta, grad eta and depth H at ``points`` (k, 2) (P1 interpolation).

        The model holds only its current state; ``time`` is accepted for the contract
        and the current state is returned (no interpolation in time).
        """
        st = self._ice_state(self._eta)
        safe = np.maximum(st["lower"], self.min_depth)
        u = np.where(st["grounded"], 0.0, self._qx / safe)
        v = np.where(st["grounded"], 0.0, self._qy / safe)
        g = self.ops.nodal_grad @ self._eta
        n = self.mesh.n_nodes
        vals = self.sampler.interpolate(points, u, v, self._eta, g[:n], g[n:], st["depth"])
        return WaterSample(*vals)

    # ----------------------------------------------------------------- diagnostics
    @property
    def eta(self) -> np.ndarray:
        """Surface elevation at the nodes, m (a copy)."""
        return self._eta.copy()

    @property
    def depth(self) -> np.ndarray:
        """Total depth H = eta - z_b at the nodes, m."""
        return self._eta - self.mesh.bed

    @property
    def discharge(self) -> np.ndarray:
        """Lower-layer unit discharge q_l (n, 2), m^2/s."""
        return np.column_stack([self._qx, self._qy])

    def node_fields(self) -> dict[str, np.ndarray]:
        """The current state on the mesh nodes, one array per field (copies; SI units).

        Returns
        -------
        dict of str to ndarray
            ``depth`` (n,) total depth H = eta - z_b, m; ``eta`` (n,) surface elevation, m;
            ``bed`` (n,) bed elevation z_b, m; ``discharge`` (n, 2) lower-layer unit
            discharge q_l, m^2/s; ``under_ice_depth`` (n,) lower-layer depth
            H' = H - Delta H (eq. 10), zero where grounded, m; ``ice_concentration`` (n,)
            N, dimensionless; ``ice_thickness`` (n,) single-layer thickness t, m;
            ``grounded`` (n,) bool, ice reaching the bed (eqs. 12-13).
        """
        st = self._ice_state(self._eta)
        return {
            "depth": st["depth"].copy(),
            "eta": self._eta.copy(),
            "bed": self.mesh.bed.copy(),
            "discharge": self.discharge,
            "under_ice_depth": st["lower"].copy(),
            "ice_concentration": np.array(self.ice.concentration, dtype=float),
            "ice_thickness": np.array(self.ice.thickness, dtype=float),
            "grounded": np.array(st["grounded"], dtype=bool),
        }

    def total_discharge(self) -> np.ndarray:
        """Total unit discharge q_l + q_i + q_s at the nodes (n, 2), m^2/s."""
        st = self._ice_state(self._eta)
        qi = self._ice_flux(st)
        g = self.ops.nodal_grad @ self._eta
        n = self.mesh.n_nodes
        if self.seepage_coefficient > 0:
            qs = np.column_stack(
                seepage_discharge(
                    g[:n], g[n:], st["layer"], self.seepage_coefficient, self.seepage_gradient_floor
                )
            )
        else:
            qs = 0.0
        return self.discharge + qi + qs

    def volume(self) -> float:
        """Water volume sum_i A_i (H - N Delta H)_i, m^3."""
        st = self._ice_state(self._eta)
        w = water_storage(st["depth"], self.ice.concentration, st["layer"])
        return float(self.mesh.nodal_area @ w)

    def boundary_discharge(self, eta: np.ndarray | None = None, qx: np.ndarray | None = None,
                           qy: np.ndarray | None = None, state: dict[str, np.ndarray] | None = None,
                           ) -> dict[str, float]:
        """Discharge through the open boundaries, m^3/s: ``inflow``, ``outflow``, ``net``.

        Lumped (trapezoidal) boundary integral of the nodal q_l + q_i, plus the element
        seepage flux through the outflow edges and the grounded inflow flux. ``state``
        may pass the ice-layer state of ``eta`` if already computed.
        """
        eta = self._eta if eta is None else eta
        qx = self._qx if qx is None else qx
        qy = self._qy if qy is None else qy
        return self._boundary_discharge(qx, qy, self._boundary_state(eta, state))

    def _boundary_discharge(self, qx, qy, level: dict) -> dict[str, float]:
        """:meth:`boundary_discharge` for the :meth:`_boundary_state` ``level`` of eta."""
        eta, state = level["eta"], level["state"]

        def state_at(nodes):
            return self._ice_state(eta, nodes) if state is None else self._subset(state, nodes)

        b = self.boundary
        st_in = level["inflow"]
        qi = self._ice_flux(st_in, b.inflow)
        fx, fy = qx[b.inflow] + qi[:, 0], qy[b.inflow] + qi[:, 1]
        q_in = -float(
            ((fx * b.inflow_normal[:, 0] + fy * b.inflow_normal[:, 1]) * b.inflow_length).sum()
        )
        if b.inflow.size and st_in["grounded"].any():
            t = self._level_inflow_targets(level)
            gi = st_in["grounded"]
            q_in += float((t[gi] * b.inflow_length[gi]).sum())
        st_out = level["outflow"]
        qi = self._ice_flux(st_out, b.outflow)
        fx, fy = qx[b.outflow] + qi[:, 0], qy[b.outflow] + qi[:, 1]
        q_out = float(
            ((fx * b.outflow_normal[:, 0] + fy * b.outflow_normal[:, 1]) * b.outflow_length).sum()
        )
        if self.seepage_coefficient > 0 and b.outflow.size and (st_out["layer"] > 0).any():
            tri, nrm, length = b.outflow_edges
            nodes = self.mesh.triangles[tri]
            ge = np.einsum("kad,ka->kd", self.mesh.grad_phi[tri], eta[nodes])  # grad eta_e
            layer_e = state_at(nodes.ravel())["layer"].reshape(nodes.shape).mean(axis=1)
            qsx, qsy = seepage_discharge(
                ge[:, 0],
                ge[:, 1],
                layer_e,
                self.seepage_coefficient,
                self.seepage_gradient_floor,
            )
            q_out += float(((qsx * nrm[:, 0] + qsy * nrm[:, 1]) * length).sum())
        return {"inflow": q_in, "outflow": q_out, "net": q_in - q_out}

    def mass_error(self) -> float:
        """(V - V_0 - net inflow volume) / V_0: the global relative mass error."""
        return (self.volume() - self.initial_volume - self.net_inflow_volume) / self.initial_volume

    def __repr__(self) -> str:
        return (
            f"FiniteElementShallowWater(mesh={self.mesh!r}, "
            f"manning_bed(mean)={float(self.manning_bed.mean())!r}, "
            f"manning_ice={self.manning_ice!r}, eddy_viscosity={self.eddy_viscosity!r}, "
            f"courant={self.courant!r}, robert_coefficient={self.robert_coefficient!r}, "
            f"raw_alpha={self.raw_alpha!r}, stabilisation={self.stabilisation!r}, "
            f"time={self.time!r})"
        )
