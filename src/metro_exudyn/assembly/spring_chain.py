"""The coil-spring set as Exudyn items: lumped-mass chains (inner, outer) on a seat, on the pad.

An assembly that another model embeds (the vehicle embeds one per axle box) between a frame point
above and an arm point below, given as Exudyn *position* markers:

    top marker --seg 0-- m_0 --seg 1-- ... -- m_{N-1} --seg N-- seat --pad-- bottom marker
                (inner chain and outer chain in parallel, both onto the same seat)

- Chain masses and the seat: ``Node1D`` + ``ObjectMass1D(referenceRotation=RotationMatrixZ(pi/2))``
  so the coordinate is the vertical displacement (docs/exudyn_notes.md §1).
- Segments: the end segments (to the top marker and to the seat) and the pad are
  ``CartesianSpringDamper`` (stiffness [0, k, 0], offset = reference distance: unstressed at the
  reference geometry); the interior segments are ``CoordinateSpringDamper`` between the Node1D
  coordinates (same results, tests/test_spring_chain.py; measured 48 vs 68 us per step for eight
  spring sets with pads, 128 coordinates, on this 2-vCPU machine).
- Segment stiffnesses from :func:`metro_exudyn.parts.spring.chain_layout` (Eq. 1 in series). The dead
  coil at each end is a rigid mass on its end surface: the bottom ones are added to the seat mass;
  the top ones belong to the frame (``top_dead_coil_mass``: the embedding model adds it there).
- Viscous damping per element, the time-domain equivalent of the loss factors:
  c = eta k / (2 pi f_ref), exact at f_ref (``[set] viscous_reference_frequency``, 58 Hz).
  With ``pad_series`` the pad is instead a generalized Maxwell series fitted to its loss factor
  (ride --damping maxwell): here its equilibrium spring, the embedding model adds the branches
  (:mod:`maxwell_links`); the steel's 0.001 stays a dashpot.
  The paper's hysteretic form (1 + i eta) k is in :mod:`metro_exudyn.solvers.spring_dynamics`.
- Block stop (coils that clash): in parallel with every segment a unilateral penalty spring that
  acts once the segment's elastic compression reaches its block travel, the segment's active coils
  times the drawing's free gap per active coil (``gap_per_active_coil``): closed coils carry the
  extra load by contact, not through the wire.  Its stiffness is ``BLOCK_STOP_STIFFNESS_RATIO``
  times the segment's, its damping while closed ``STOP_DAMPING_RATIO`` (see there); a
  ``CoordinateSpringDamper`` / ``CartesianSpringDamper`` with a compiled symbolic force
  ``max(k (x - s) + c min((x - s) / z_d, 1) x', 0)`` for x > s (the damping ramped in over
  ``CONTACT_DAMPING_RAMP_M``: the force is continuous at touch; branch-free, no Python in the step).  Its offset
  is set from the settled segment's own (``arm_block_stops``, called by ``settle_preload``), so
  the stop closes at the segment's free-length compression n_e g whatever the preload is.

Gravity and preload are not applied here: the embedding model loads the assembly and solves the
statics (:func:`add_gravity` adds the weights of the masses added here).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    CartesianSpringDamper,
    CoordinateSpringDamper,
    LoadCoordinate,
    MarkerBodyPosition,
    MarkerNodeCoordinate,
    Node1D,
    ObjectMass1D,
)
from exudyn.utilities import CreateSymbolicUserFunction, RotationMatrixZ

from metro_exudyn.parts.spring import (
    SPRING_NAMES,
    ChainLayout,
    CoilSpring,
    SpringSet,
    chain_layout,
    gap_per_active_coil,
    pad_stiffness,
)

_VERTICAL = RotationMatrixZ(math.pi / 2)   # Mass1D local x -> global y
esym = exu.symbolic

# Penalty stiffness of a closed segment, as a multiple of the segment's own stiffness: the closed
# segment is 1 + ratio = 101 times stiffer than the open one.  Not the physical value: the wire-on-
# wire line contact of one coil turn (Hertz, E* ~ 115 GPa over pi D) is ~1e10 N/m, 1e4 x an
# interior segment, which the 2e-4 s step cannot resolve (a 1.5 kg chain mass on it rings at
# ~13 kHz).  What matters is that the results stop depending on it: docs/spring.md#coils-that-clash-the-chains-block-stop
# measures 50 / 100 / 200 (tests/test_coil_contact.py checks the closed/open stiffness jump).
BLOCK_STOP_STIFFNESS_RATIO = 100.0
_STOP_OPEN = 1e3   # offset [m] of a stop that is not armed yet: never reached
# Damping of a closed stop, as the damping ratio of a chain mass ringing on it: 0.11 is a coefficient
# of restitution e = exp(-pi zeta / sqrt(1 - zeta^2)) = 0.7, steel on steel at low impact speed
# (Goldsmith, Impact, 1960); 0 gives the undamped penalty (docs/spring.md#coils-that-clash-the-chains-block-stop)
STOP_DAMPING_RATIO = 0.11
CONTACT_DAMPING_RAMP_M = 2e-5   # numerical: overlap over which a closed stop's damping comes in (stop_law)


@dataclass
class ChainItems:
    """One spring's chain in an Exudyn system."""

    layout: ChainLayout
    nodes: list[int]                 # Node1D numbers, top first
    segment_objects: list[int]       # N + 1 connectors, top first
    segment_stiffness: np.ndarray    # [N/m]
    segment_damping: np.ndarray      # [N s/m]
    stop_objects: list[int] = field(default_factory=list)   # block stops, one per segment, top first
    block_travel: np.ndarray | None = None                  # n_e g: free-length compression at block [m]
    stop_stiffness: np.ndarray | None = None                # penalty stiffness of each stop [N/m]
    stop_damping: np.ndarray | None = None                  # its damping while closed [N s/m]
    symbolic: list = field(default_factory=list)            # compiled user functions: keep alive


@dataclass
class SpringSetItems:
    spring_set: SpringSet
    layouts: dict[str, ChainLayout]          # "inner", "outer"
    nodes: dict[str, list[int]]              # Node1D numbers of each chain's masses, top first
    seat_node: int                           # spring seat (between springs and pad)
    segment_objects: dict[str, list[int]]    # N+1 connector objects per spring, top first
    pad_object: int
    top_marker: int
    bottom_marker: int
    segment_stiffness: dict[str, np.ndarray] # per spring, N+1 values [N/m]
    segment_damping: dict[str, np.ndarray]   # per spring, N+1 values [N s/m]
    pad_stiffness: float                     # [N/m]
    pad_damping: float                       # [N s/m]
    seat_mass: float                         # seat node mass: seat plate + bottom dead coils [kg]
    top_dead_coil_mass: float                # top dead coils of both springs (frame side) [kg]
    viscous_reference_frequency: float       # [Hz]
    node_mass: dict[int, float] = field(default_factory=dict)   # every node added here -> mass
    pad_equilibrium_stiffness: float = 0.0   # the pad connector's stiffness (r_0 k for a Maxwell pad) [N/m]
    pad_branches: list = field(default_factory=list)   # Maxwell pad: (branch coordinate number, k_j)
    stop_objects: dict = field(default_factory=dict)   # per spring: block-stop connectors, top first
    block_travel: dict = field(default_factory=dict)   # per spring: n_e g per segment [m]
    stop_stiffness: dict = field(default_factory=dict) # per spring: penalty stiffness per segment [N/m]
    stop_damping: dict = field(default_factory=dict)   # per spring: damping of each closed stop [N s/m]
    symbolic: list = field(default_factory=list)       # compiled stop functions: keep alive


def viscous_damping(stiffness, loss_factor: float, reference_frequency: float):
    """Viscous equivalent of a loss factor, exact at the reference frequency: c = eta k / (2 pi f_ref)."""
    return loss_factor * np.asarray(stiffness, dtype=float) / (2.0 * math.pi * reference_frequency)


def add_mass_1d(mbs, mass: float, x: float, y: float) -> tuple[int, int]:
    """A vertical 1-D mass at (x, y): returns (node, object)."""
    node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                              initialVelocities=[0.0]))
    obj = mbs.AddObject(ObjectMass1D(nodeNumber=node, mass=mass, referencePosition=[x, y, 0.0],
                                     referenceRotation=_VERTICAL))
    return node, obj


def _link(mbs, m0: int, m1: int, dy: float, k: float, c: float) -> int:
    return mbs.AddObject(CartesianSpringDamper(markerNumbers=[m0, m1], stiffness=[0.0, k, 0.0],
                                               damping=[0.0, c, 0.0], offset=[0.0, dy, 0.0]))


def stop_law(z, v, k, d):
    """Stop force at overlap z (> 0: closed) and closing speed v, as a compiled symbolic expression:
    max(k z + d min(z / z_d, 1) v, 0) while closed, else 0, branch-free.  The dashpot never pulls the
    coils apart (Hunt-Crossley-like clipping) and comes in over the first ``CONTACT_DAMPING_RAMP_M``
    of overlap, so that the force is continuous where the coils meet: a jump d v there made Newton
    fail at clashes (the chain's stopped runs: Exudyn then halved the step) and cost the helix's
    contacts 3 x the iterations."""
    return esym.max(k * z + d * esym.min(z * (1.0 / CONTACT_DAMPING_RAMP_M), 1) * v, 0) * 0.5 * (1 + esym.sign(z))


def stop_force(z, v, k, d) -> np.ndarray:
    """:func:`stop_law` on arrays (the force Exudyn integrates, recovered from the records) [N]."""
    ramp = np.minimum(z / CONTACT_DAMPING_RAMP_M, 1.0)
    return np.where(z > 0.0, np.maximum(k * z + d * ramp * v, 0.0), 0.0)


def _coordinate_stop(mbs, upper: int, lower: int, k: float, c: float = 0.0):
    """Unilateral spring-damper on two vertical coordinates [upper, lower]: force
    max(k (u - s) + c u', 0) while u > s, u = q_lower - q_upper (compression) and s its offset (not
    armed: never reached)."""
    def f(mbs, t, itemIndex, u, v, k, d, offset):
        return stop_law(u - offset, v, k, d)
    o = mbs.AddObject(CoordinateSpringDamper(markerNumbers=[upper, lower], stiffness=k, damping=c,
                                             offset=_STOP_OPEN, springForceUserFunction=f))
    sym = CreateSymbolicUserFunction(mbs, f, "springForceUserFunction", o)
    mbs.SetObjectParameter(o, "springForceUserFunction", sym)
    return o, sym


def _cartesian_stop(mbs, upper: int, lower: int, k: float, c: float = 0.0):
    """Unilateral vertical spring between two position markers [upper, lower]: Exudyn hands the user
    function u = p_lower - p_upper - offset, which grows as the link shortens; with the offset at
    the y distance where the stop closes the force is k max(u_y, 0) (the linear link's sign)."""
    def f(mbs, t, itemIndex, u, v, k, d, offset):
        return esym.Vector([0, stop_law(u[1], v[1], k[1], d[1]), 0])
    o = mbs.AddObject(CartesianSpringDamper(markerNumbers=[upper, lower], stiffness=[0.0, k, 0.0],
                                            damping=[0.0, c, 0.0], offset=[0.0, _STOP_OPEN, 0.0],
                                            springForceUserFunction=f))
    sym = CreateSymbolicUserFunction(mbs, f, "springForceUserFunction", o)
    mbs.SetObjectParameter(o, "springForceUserFunction", sym)
    return o, sym


def add_chain(mbs, spring: CoilSpring, top_marker: int, bottom_marker: int, top_y: float,
              bottom_y: float, x: float, viscous_reference_frequency: float,
              interior: str = "coordinate", block_stop: bool = False,
              stop_ratio: float = BLOCK_STOP_STIFFNESS_RATIO, bottom_coordinate: int | None = None) -> ChainItems:
    """One spring's chain between two position markers (top at ``top_y``, bottom at ``bottom_y``).

    The masses sit along the line at their wire positions (active coils from the top).
    ``block_stop``: a unilateral stop in parallel with each segment (module docstring), penalty
    ``stop_ratio`` x the segment's stiffness; ``bottom_coordinate``: the bottom point's vertical
    coordinate marker if it has one (a Node1D seat), so that the bottom stop acts on coordinates
    too (cheaper than on positions)."""
    if not top_y > bottom_y:
        raise ValueError(f"top_y {top_y} must be above bottom_y {bottom_y}")
    lay = chain_layout(spring)
    k = lay.segment_stiffnesses
    c = viscous_damping(k, spring.loss_factor, viscous_reference_frequency)
    ys = top_y - (top_y - bottom_y) * lay.mass_coils_from_top / spring.active_coils
    nodes, pos, coord = [], [], []
    for m, y in zip(lay.masses, ys):
        n, o = add_mass_1d(mbs, float(m), x, float(y))
        nodes.append(n)
        pos.append(mbs.AddMarker(MarkerBodyPosition(bodyNumber=o, localPosition=[0.0, 0.0, 0.0])))
        coord.append(mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=0)))
    y_pts = np.r_[top_y, ys, bottom_y]
    objs = [_link(mbs, top_marker, pos[0], ys[0] - top_y, k[0], c[0])]
    for e in range(1, len(nodes)):
        if interior == "coordinate":   # acts on displacements: no offset needed
            objs.append(mbs.AddObject(CoordinateSpringDamper(markerNumbers=[coord[e - 1], coord[e]],
                                                             stiffness=float(k[e]), damping=float(c[e]))))
        else:
            objs.append(_link(mbs, pos[e - 1], pos[e], y_pts[e + 1] - y_pts[e], k[e], c[e]))
    objs.append(_link(mbs, pos[-1], bottom_marker, bottom_y - ys[-1], k[-1], c[-1]))
    items = ChainItems(lay, nodes, objs, k, c)
    if block_stop:
        ends = [top_marker, *pos, bottom_marker]
        coords = [None, *coord, bottom_coordinate]
        m = np.asarray(lay.masses, dtype=float)
        damping = []
        for e in range(len(objs)):
            kc = stop_ratio * float(k[e])
            # the lighter chain mass beside the segment rings on the closed stop: damping ratio
            # STOP_DAMPING_RATIO of that oscillator, c = 2 zeta sqrt(k_c m)
            m_e = float(min(m[max(e - 1, 0)], m[min(e, len(m) - 1)]))
            cc = 2.0 * STOP_DAMPING_RATIO * math.sqrt(kc * m_e)
            damping.append(cc)
            if interior == "coordinate" and coords[e] is not None and coords[e + 1] is not None:
                o, sym = _coordinate_stop(mbs, coords[e], coords[e + 1], kc, cc)
            else:
                o, sym = _cartesian_stop(mbs, ends[e], ends[e + 1], kc, cc)
            items.stop_objects.append(o)
            items.symbolic.append(sym)
        items.block_travel = lay.segment_coils * gap_per_active_coil(spring)
        items.stop_stiffness = stop_ratio * np.asarray(k, dtype=float)
        items.stop_damping = np.asarray(damping)
    return items


def _reference_dy(mbs, link: int) -> float:
    """Reference y distance lower minus upper of a Cartesian link's two markers [m]."""
    m0, m1 = mbs.GetObjectParameter(link, "markerNumbers")
    ref = exu.ConfigurationType.Reference
    y = [mbs.GetMarkerOutput(m, exu.OutputVariableType.Position, configuration=ref)[1] for m in (m0, m1)]
    return float(y[1] - y[0])


def stop_margin(mbs, stop: int) -> float:
    """How far an armed block stop is from closing in the current state [m] (negative: closed)."""
    out = exu.OutputVariableType
    m0, m1 = mbs.GetObjectParameter(stop, "markerNumbers")
    off = mbs.GetObjectParameter(stop, "offset")
    if np.ndim(off) == 0:
        u = mbs.GetMarkerOutput(m1, out.Coordinates)[0] - mbs.GetMarkerOutput(m0, out.Coordinates)[0]
        return float(off - u)
    dy = mbs.GetMarkerOutput(m1, out.Position)[1] - mbs.GetMarkerOutput(m0, out.Position)[1]
    return float(off[1] - dy)


def arm_block_stops(mbs, items) -> float:
    """Set every block stop of a spring set (:class:`SpringSetItems`; others have none) to close
    when its segment's elastic compression reaches the block travel n_e g, from the segment
    connector's current offset (call after the preload offsets are settled).  Returns the smallest
    margin to block over the set's segments in the current state [m] (inf without stops; negative:
    coils closed in the static state, the caller solves the statics again)."""
    margin = math.inf
    for name, stops in getattr(items, "stop_objects", {}).items():
        margin = min(margin, arm_chain_stops(mbs, items.segment_objects[name], stops, items.block_travel[name]))
    return margin


def arm_chain_stops(mbs, segment_objects: list[int], stop_objects: list[int], travel: np.ndarray) -> float:
    """:func:`arm_block_stops` for one chain (:class:`ChainItems` ``segment_objects``,
    ``stop_objects``, ``block_travel``); returns its smallest margin to block [m]."""
    margin = math.inf
    for e, (seg, stop) in enumerate(zip(segment_objects, stop_objects)):
        off = mbs.GetObjectParameter(seg, "offset")
        if np.ndim(off):   # Cartesian segment [upper, lower]: compression x = dy - off_y
            off = float(off[1])
            if np.ndim(mbs.GetObjectParameter(stop, "offset")) == 0:   # stop on the coordinates: dy = dy_ref + u
                off -= _reference_dy(mbs, seg)
        if np.ndim(mbs.GetObjectParameter(stop, "offset")):   # closes at dy = off_y + s
            mbs.SetObjectParameter(stop, "offset", [0.0, float(off) + float(travel[e]), 0.0])
        else:              # coordinate: compression x = u - off; closes at u = off + s
            mbs.SetObjectParameter(stop, "offset", float(off) + float(travel[e]))
        margin = min(margin, stop_margin(mbs, stop))
    return margin


def seat_height(spring_set: SpringSet, top_y: float, bottom_y: float) -> float:
    """Seat height: the pad's height above the bottom point (held inside the span)."""
    span = top_y - bottom_y
    return bottom_y + min(spring_set.pad.height, 0.5 * span)


def add_spring_set(mbs, spring_set: SpringSet, top_marker: int, bottom_marker: int, top_y: float,
                   bottom_y: float, x: float = 0.0, viscous_reference_frequency: float | None = None,
                   interior: str = "coordinate", pad_series=None, block_stop: bool = False) -> SpringSetItems:
    """Inner and outer chains from ``top_marker`` onto a seat, the pad from the seat onto
    ``bottom_marker``. All links start unstressed at the reference heights.  ``pad_series``
    (a :class:`~metro_exudyn.parts.viscoelastic.MaxwellSeries`): the pad connector is that series'
    equilibrium spring r_0 k without dashpot; the embedding model adds its branches.  ``block_stop``:
    the block stops of both chains (module docstring)."""
    if not top_y > bottom_y:
        raise ValueError(f"top_y {top_y} must be above bottom_y {bottom_y}")
    f_ref = viscous_reference_frequency or spring_set.viscous_reference_frequency
    layouts = {n: chain_layout(spring_set.spring(n)) for n in SPRING_NAMES}
    y_seat = seat_height(spring_set, top_y, bottom_y)
    seat_mass = spring_set.seat_mass + sum(lay.dead_coil_mass for lay in layouts.values())
    seat_node, seat_obj = add_mass_1d(mbs, seat_mass, x, y_seat)
    seat_pos = mbs.AddMarker(MarkerBodyPosition(bodyNumber=seat_obj, localPosition=[0.0, 0.0, 0.0]))
    seat_coord = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=seat_node, coordinate=0)) if block_stop else None
    chains = {n: add_chain(mbs, spring_set.spring(n), top_marker, seat_pos, top_y, y_seat, x, f_ref, interior,
                           block_stop=block_stop, bottom_coordinate=seat_coord)
              for n in SPRING_NAMES}
    k_pad = pad_stiffness(spring_set.pad)
    c_pad = float(viscous_damping(k_pad, spring_set.pad.loss_factor, f_ref))
    k_link = k_pad
    if pad_series is not None:   # the equilibrium spring of the series; the embedding model adds the branches
        k_link, c_pad = pad_series.equilibrium_ratio * k_pad, 0.0
    pad = _link(mbs, seat_pos, bottom_marker, bottom_y - y_seat, k_link, c_pad)
    node_mass = {seat_node: seat_mass}
    for ch in chains.values():
        node_mass.update(zip(ch.nodes, (float(m) for m in ch.layout.masses)))
    return SpringSetItems(
        spring_set=spring_set, layouts=layouts, nodes={n: ch.nodes for n, ch in chains.items()},
        seat_node=seat_node, segment_objects={n: ch.segment_objects for n, ch in chains.items()},
        pad_object=pad, top_marker=top_marker, bottom_marker=bottom_marker,
        segment_stiffness={n: ch.segment_stiffness for n, ch in chains.items()},
        segment_damping={n: ch.segment_damping for n, ch in chains.items()},
        pad_stiffness=k_pad, pad_damping=c_pad, seat_mass=seat_mass,
        top_dead_coil_mass=sum(lay.dead_coil_mass for lay in layouts.values()),
        viscous_reference_frequency=f_ref, node_mass=node_mass,
        pad_equilibrium_stiffness=k_link,
        stop_objects={n: ch.stop_objects for n, ch in chains.items() if ch.stop_objects},
        block_travel={n: ch.block_travel for n, ch in chains.items() if ch.stop_objects},
        stop_stiffness={n: ch.stop_stiffness for n, ch in chains.items() if ch.stop_objects},
        stop_damping={n: ch.stop_damping for n, ch in chains.items() if ch.stop_objects},
        symbolic=[f for ch in chains.values() for f in ch.symbolic])


def add_gravity(mbs, items: SpringSetItems, g: float = 9.81) -> list[int]:
    """Weight of every mass this assembly added (chains and seat with its dead coils)."""
    loads = []
    for node, m in items.node_mass.items():
        mk = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        loads.append(mbs.AddLoad(LoadCoordinate(markerNumber=mk, load=-m * g)))
    return loads


# --- post-processing ------------------------------------------------------------------------

def _compression(u_points: np.ndarray, k: np.ndarray, c: np.ndarray, v_points: np.ndarray | None) -> np.ndarray:
    """Axial force of links between consecutive points (top first), compression positive."""
    du = u_points[..., 1:] - u_points[..., :-1]          # lower minus upper displacement
    f = du * k
    if v_points is not None:
        f = f + (v_points[..., 1:] - v_points[..., :-1]) * c
    return f


def segment_forces(items: SpringSetItems, spring: str, u_top, u_chain, u_seat,
                   v_top=None, v_chain=None, v_seat=None) -> np.ndarray:
    """Axial force of each of the N + 1 segments of one spring [N], compression positive.

    ``u_top``/``u_seat``: vertical displacement of the top point / the seat, shape (T,) or scalar;
    ``u_chain``: the chain masses' displacements, shape (T, N); velocities likewise (optional: the
    viscous part is added when ``v_chain`` is given; a boundary velocity left out counts as zero).
    Returns shape (T, N + 1), top segment first."""
    u = np.column_stack([np.atleast_1d(u_top), np.atleast_2d(u_chain), np.atleast_1d(u_seat)])
    v = None
    if v_chain is not None:
        v = np.column_stack([np.atleast_1d(0.0 if v_top is None else v_top), np.atleast_2d(v_chain),
                             np.atleast_1d(0.0 if v_seat is None else v_seat)])
    return _compression(u, items.segment_stiffness[spring], items.segment_damping[spring], v)


def pad_force(items: SpringSetItems, u_seat, u_bottom, v_seat=None, v_bottom=None) -> np.ndarray:
    """Pad force [N], compression positive (seat moving down onto the bottom point)."""
    f = items.pad_stiffness * (np.asarray(u_bottom) - np.asarray(u_seat))
    if v_seat is not None or v_bottom is not None:
        f = f + items.pad_damping * (np.asarray(0.0 if v_bottom is None else v_bottom)
                                     - np.asarray(0.0 if v_seat is None else v_seat))
    return f


def node_indices(mbs, nodes) -> np.ndarray:
    """ODE2 coordinate index of each Node1D (after Assemble)."""
    return np.array([mbs.GetNodeODE2Index(n) for n in nodes], dtype=int)


def segment_forces_from_solution(mbs, items: SpringSetItems, spring: str, q, u_top,
                                 q_t=None, v_top=None) -> np.ndarray:
    """:func:`segment_forces` from ODE2 coordinate histories ``q`` (T, n_ODE2) (and ``q_t``);
    the top point's displacement comes from the embedding model."""
    q = np.atleast_2d(q)
    idx = node_indices(mbs, items.nodes[spring])
    i_seat = mbs.GetNodeODE2Index(items.seat_node)
    if q_t is None:
        return segment_forces(items, spring, u_top, q[:, idx], q[:, i_seat])
    q_t = np.atleast_2d(q_t)
    return segment_forces(items, spring, u_top, q[:, idx], q[:, i_seat], v_top, q_t[:, idx], q_t[:, i_seat])
