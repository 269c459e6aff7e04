"""The spring set with helical-wire springs as Exudyn items (``ride --spring-model helix``).

Each spring is its Craig-Bampton reduced helix (:mod:`metro_exudyn.assembly.helix_reduced`), an
``ObjectGenericODE2`` over [seat node, top-plate node, modal node]: its bottom end plate is the
spring seat (a vertical 1-D mass, both springs stand on it), its top end plate a vertical 1-D node
bolted to the frame point by a stiff link (``BOLT_STIFFNESS``). The pad joins the seat to the arm
point as in the chain set (:mod:`metro_exudyn.assembly.spring_chain`), so the rest of the vehicle is
unchanged.

- Preload: a constant force vector K q_u makes each helix carry its share of the set's preload at
  the reference geometry (q_u = its unloaded state, top plate F / k higher), as the chain's
  connectors do after ``settle_preload``; its weight is -g M r (r: rigid vertical translation).
- Damping: stiffness-proportional, D = eta / (2 pi f_ref) K, the same viscous equivalent of the
  steel loss factor as the chain's elements (exact at f_ref).
- Recovery: section forces at every element mid-point and the axial clearance between each wire
  point and the wire one turn above are linear in the reduced coordinates (``section_map``,
  ``gap_map``).
- Coil contact (coils that clash, ``coil_contact``): the chosen wire-point pairs one turn apart
  keep their axial displacements as Craig-Bampton interface coordinates (``contact_nodes``), and a
  unilateral penalty spring acts between each pair once its clearance g0 + z_upper - z_lower closes:
  force max(k_c (-gap) + c_c (-gap)', 0) while closed, 0 open (a ``CoordinateSpringDamper`` on the two
  coordinates with a compiled symbolic force, branch-free, as the chain's block stop). k_c is
  ``COIL_CONTACT_STIFFNESS_RATIO`` times the pair's own static gap stiffness (the force that closes
  the gap per metre with both plates held), c_c the chain stop's damping ratio on the pair's
  lighter interface mass.  The section forces are recovered from all the coordinates, the contact
  ones included: the stress history carries what the contact does to the wire.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
import scipy.sparse as sp
from exudyn.itemInterface import (
    CartesianSpringDamper,
    CoordinateSpringDamper,
    MarkerBodyPosition,
    MarkerNodeCoordinate,
    NodeGenericODE2,
    ObjectGenericODE2,
)
from exudyn.utilities import CreateSymbolicUserFunction

from metro_exudyn.assembly.helix_reduced import ReducedHelix, craig_bampton
from metro_exudyn.assembly.spring_chain import (
    STOP_DAMPING_RATIO,
    add_mass_1d,
    seat_height,
    stop_force,
    stop_law,
    viscous_damping,
)
from metro_exudyn.parts.helix import build_helix, coil_gaps
from metro_exudyn.parts.helix_beam import BeamModel, assemble, element_transform
from metro_exudyn.parts.spring import SPRING_NAMES, SpringSet, pad_stiffness, preload_share

BOLT_STIFFNESS = 1e9        # numerical: top plate bolted to the frame (1.4 kHz with the plate masses)
TOP_PLATE_NODE_MASS = 0.01  # numerical: the top plate's own node mass [kg] (the dead coils are in the helices)
GRAVITY = 9.81
esym = exu.symbolic
# Penalty of a closed coil pair, as a multiple of the pair's own static gap stiffness (both plates
# held; ~5.9e5 N/m inner, ~7.9e5 N/m outer): the chain's block-stop ratio.  Not the physical line
# contact (~1e10 N/m), which the 2e-4 s step cannot resolve.  Not converged in it: corrugation +
# crush load, 1.5 s ride, 100 x against 300 x: peak corrected shear inner 967 / 1020 MPa, outer
# 685 / 758 MPa, largest pair force inner 10.4 / 18.6 kN, outer 19.5 / 48.5 kN, outer pairs pressing
# 53 / 35 % of the time; CPU 92 / 158 s (linear helix: 1.7 s).
COIL_CONTACT_STIFFNESS_RATIO = 100.0


@dataclass
class HelixSpring:
    model: BeamModel
    reduced: ReducedHelix
    object: int
    modal_node: int
    unloaded_state: np.ndarray        # q_u, reduced coordinates of the unloaded spring
    section_map: np.ndarray           # (n_el * 6, n_q): mid-point section forces (N, V2, V3, T, M2, M3)
    gap_map: np.ndarray               # (n_pairs, n_q): clearance change per reduced coordinate
    gap_static: np.ndarray            # clearance at the reference (preloaded) geometry [m]
    gap_coils_from_bottom: np.ndarray
    contact: "HelixContacts | None" = None   # coil-to-coil contact pairs in the dynamics (coil_contact)


@dataclass
class HelixContacts:
    """The unilateral coil contacts of one helix: pair p acts between reduced coordinates
    ``coordinates[p]`` = (upper, lower) (indices into [z_bottom, z_top, z_contact..., eta...]), gap
    ``gap_static[p]`` + q_upper - q_lower."""

    pairs: list                       # (lower wire node, upper wire node)
    rows: np.ndarray                  # row of each pair in the gap operator (gap_map, gap_static)
    coordinates: np.ndarray           # (n_pairs, 2): reduced-coordinate indices (upper, lower)
    gap_static: np.ndarray            # clearance at the reference geometry [m]
    stiffness: np.ndarray             # penalty k_c [N/m]
    damping: np.ndarray               # c_c while closed [N s/m]
    pair_stiffness: np.ndarray        # the pair's static gap stiffness (plates held) [N/m]
    stiffness_ratio: float
    objects: list = field(default_factory=list)
    symbolic: list = field(default_factory=list)   # compiled user functions: keep alive

    def gaps(self, q: np.ndarray) -> np.ndarray:
        """Clearance of every pair [m] for reduced coordinates q (..., n_q) (negative: penetration)."""
        return self.gap_static + q[..., self.coordinates[:, 0]] - q[..., self.coordinates[:, 1]]

    def forces(self, q: np.ndarray, q_t: np.ndarray) -> np.ndarray:
        """Contact force of every pair [N] (the penalty law Exudyn integrates), >= 0."""
        z = -self.gaps(q)
        v = q_t[..., self.coordinates[:, 1]] - q_t[..., self.coordinates[:, 0]]
        return stop_force(z, v, self.stiffness, self.damping)


@dataclass
class HelixSetItems:
    """Like :class:`metro_exudyn.assembly.spring_chain.SpringSetItems` for the vehicle, with no chains."""

    spring_set: SpringSet
    helices: dict
    seat_node: int
    top_node: int
    pad_object: int
    top_marker: int
    bottom_marker: int
    pad_stiffness: float
    pad_damping: float
    seat_mass: float
    helix_mass: float
    viscous_reference_frequency: float
    layouts: dict = field(default_factory=dict)
    nodes: dict = field(default_factory=lambda: {n: [] for n in SPRING_NAMES})
    segment_objects: dict = field(default_factory=lambda: {n: [] for n in SPRING_NAMES})
    segment_stiffness: dict = field(default_factory=dict)
    segment_damping: dict = field(default_factory=dict)
    top_dead_coil_mass: float = 0.0
    node_mass: dict = field(default_factory=dict)
    pad_equilibrium_stiffness: float = 0.0   # as SpringSetItems; the helix ride's pad is always a dashpot
    pad_branches: list = field(default_factory=list)

    def coordinate_indices(self, mbs, name: str) -> np.ndarray:
        """ODE2 indices of one helix's reduced coordinates [z_bottom, z_top, eta...] (after Assemble)."""
        h = self.helices[name]
        m0 = mbs.GetNodeODE2Index(h.modal_node)
        return np.r_[mbs.GetNodeODE2Index(self.seat_node), mbs.GetNodeODE2Index(self.top_node),
                     m0 + np.arange(h.reduced.n_coordinates - 2)]


def _section_force_operator(model: BeamModel) -> sp.csr_matrix:
    """(n_el * 6, n_dof): mid-point section forces 0.5 (f[6:12] - f[0:6]) of f = K_e T u_e."""
    n_el = len(model.frames)
    rows, cols, vals = [], [], []
    P = np.hstack([-0.5 * np.eye(6), 0.5 * np.eye(6)])
    for e in range(n_el):
        A = P @ model.local_stiffness[e] @ element_transform(model.frames[e])
        r, c = np.meshgrid(6 * e + np.arange(6), 6 * e + np.arange(12), indexing="ij")
        rows.append(r.ravel()), cols.append(c.ravel()), vals.append(A.ravel())
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(6 * n_el, model.n_dof))


def _gap_operator(model: BeamModel, with_nodes: bool = False):
    """(G, static gap, coils from bottom of the lower point) of every wire-point pair one turn apart:
    clearance change G u per wire DOF; ``with_nodes``: also the lower nodes (the upper one is a coil
    higher)."""
    g = model.geometry
    step = g.elements_per_coil
    lower = np.arange(g.n_nodes - step)
    ok = np.abs(g.phi[lower + step] - g.phi[lower] - 2 * math.pi) < 1e-9
    lower = lower[ok]
    G = sp.lil_matrix((len(lower), model.n_dof))
    for r, i in enumerate(lower):
        G[r, 6 * (i + step) + 2] = 1.0
        G[r, 6 * i + 2] = -1.0
    x, gap = coil_gaps(g)
    static = np.interp(g.coils_from_bottom[lower], x, gap)
    if with_nodes:
        return G.tocsr(), static, g.coils_from_bottom[lower], lower
    return G.tocsr(), static, g.coils_from_bottom[lower]


CONTACT_PAIRS = 8   # candidate coil-to-coil contact pairs per spring (interface coordinates of its reduction)


def contact_candidates(model: BeamModel, n_pairs: int = CONTACT_PAIRS,
                       min_gap: np.ndarray | None = None, min_spacing: int = 1,
                       max_gap: float | None = None) -> list[tuple[int, int, float]]:
    """The wire-point pairs one turn apart, both points on active coils, with the smallest gaps:
    (lower node, upper node, static gap [m]), smallest first.  ``min_gap`` (per pair of the gap
    operator, e.g. static + the smallest change over a linear ride) ranks them where the gaps close;
    without it the static gaps do (uniform over the active coils of a uniform pitch: then the order
    along the wire decides).  Pairs touching a dead coil are left out: that contact is the end seat,
    not a clash.  ``min_spacing``: picked pairs at least this many wire nodes apart (pairs spread
    along a closing arc instead of crowding its deepest point); ``max_gap``: only pairs whose rank
    gap is at most this [m] (e.g. 0: those that close)."""
    geom = model.geometry
    _, gap0, x, lower = _gap_operator(model, with_nodes=True)
    dead = geom.dead_coils_per_end
    active = (x > dead + 1e-9) & (x + 1.0 < geom.total_coils - dead - 1e-9)
    rank = gap0 if min_gap is None else np.asarray(min_gap, dtype=float)
    if max_gap is not None:
        active &= rank <= max_gap
    idx = np.flatnonzero(active)
    order = idx[np.argsort(rank[idx], kind="stable")]
    if min_spacing <= 1:
        pick = order[:n_pairs]
    else:
        chosen: list[int] = []
        for r in order:
            if len(chosen) == n_pairs:
                break
            if all(abs(int(lower[r]) - int(lower[c])) >= min_spacing for c in chosen):
                chosen.append(int(r))
        pick = np.asarray(chosen, dtype=int)
    step = geom.elements_per_coil
    return [(int(lower[r]), int(lower[r] + step), float(gap0[r])) for r in pick]


def build_helix_spring(spring, static_force: float, contact_nodes=()) -> tuple[BeamModel, ReducedHelix]:
    model = assemble(build_helix(spring, static_force))
    return model, craig_bampton(model, contact_nodes=contact_nodes)


def unloaded_state(red: ReducedHelix, force: float) -> np.ndarray:
    """q_u: reduced coordinates of the unloaded spring about the reference (preloaded) geometry,
    bottom plate fixed: the top plate raised so that K q_u carries ``force`` [N] at the plates only
    (the contact coordinates follow the wire, free of force)."""
    K = red.stiffness
    q_u = np.zeros(red.n_coordinates)
    if not red.interface_nodes:
        q_u[1] = force / K[1, 1]          # block-diagonal CB: the top plate F / k above the reference
        return q_u
    nb = red.n_interface                  # the interface block is the static condensation (modes decouple)
    rhs = np.zeros(nb - 1)
    rhs[0] = force
    q_u[1:nb] = np.linalg.solve(K[1:nb, 1:nb], rhs)
    return q_u


def _pair_contacts(model: BeamModel, red: ReducedHelix, pairs, gap0_rows: np.ndarray, rows: np.ndarray,
                   ratio: float) -> HelixContacts:
    """Pair data of :class:`HelixContacts` (no Exudyn items yet): coordinates, static gaps,
    the pairs' static gap stiffness from the condensed interface stiffness with both plates held,
    penalty and damping (module docstring)."""
    where = {n: 2 + j for j, n in enumerate(red.interface_nodes)}
    coords = np.array([(where[up], where[lo]) for lo, up in pairs], dtype=int)
    nb = red.n_interface
    flex = np.linalg.inv(red.stiffness[2:nb, 2:nb])          # plates held
    i, j = coords[:, 0] - 2, coords[:, 1] - 2
    k_pair = 1.0 / (flex[i, i] + flex[j, j] - 2.0 * flex[i, j])
    kc = ratio * k_pair
    m = np.minimum(np.diag(red.mass)[coords[:, 0]], np.diag(red.mass)[coords[:, 1]])
    cc = 2.0 * STOP_DAMPING_RATIO * np.sqrt(kc * m)
    return HelixContacts(list(pairs), np.asarray(rows, dtype=int), coords, np.asarray(gap0_rows, dtype=float),
                         kc, cc, k_pair, ratio)


def _contact_law(mbs, t, itemIndex, u, v, k, d, offset):
    """Penetration z = u - offset (u = q_lower - q_upper, offset the static gap) and its rate v: the
    chains' block-stop law (spring_chain.stop_law: damping ramped in, never pulling apart)."""
    return stop_law(u - offset, v, k, d)


def _add_contact_items(mbs, contacts: HelixContacts, modal_node: int) -> None:
    """One unilateral ``CoordinateSpringDamper`` per pair on the modal node's contact coordinates."""
    markers = {}
    for (up, lo), g0, k, c in zip(contacts.coordinates, contacts.gap_static, contacts.stiffness, contacts.damping):
        for qi in (up, lo):
            if qi not in markers:
                markers[qi] = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=modal_node, coordinate=int(qi) - 2))
        o = mbs.AddObject(CoordinateSpringDamper(markerNumbers=[markers[up], markers[lo]], stiffness=float(k),
                                                 damping=float(c), offset=float(g0),
                                                 springForceUserFunction=_contact_law))
        sym = CreateSymbolicUserFunction(mbs, _contact_law, "springForceUserFunction", o)
        mbs.SetObjectParameter(o, "springForceUserFunction", sym)
        contacts.objects.append(o)
        contacts.symbolic.append(sym)


@dataclass(frozen=True)
class CoilContactSpec:
    """Which wire-point pairs get a unilateral contact in the helix ride: {spring name: ((lower
    node, upper node), ...)} and the penalty ratio (``COIL_CONTACT_STIFFNESS_RATIO``)."""

    pairs: dict
    stiffness_ratio: float = COIL_CONTACT_STIFFNESS_RATIO

    def __bool__(self) -> bool:
        return any(len(p) for p in self.pairs.values())


def _container(matrix):
    mc = exu.MatrixContainer()
    mc.SetWithSparseMatrix(sp.csr_matrix(matrix), useDenseMatrix=False)
    return mc


def add_helix_spring_set(mbs, spring_set: SpringSet, top_marker: int, bottom_marker: int, top_y: float,
                         bottom_y: float, x: float = 0.0, viscous_reference_frequency: float | None = None,
                         cache: dict | None = None, coil_contact: CoilContactSpec | None = None) -> HelixSetItems:
    """Both helices from a bolted top plate onto the seat, the pad from the seat onto ``bottom_marker``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    spring_set : SpringSet
    top_marker, bottom_marker : int
        Position markers of the frame point above and the arm point below.
    top_y, bottom_y : float
        Their reference heights [m].
    x : float
        Horizontal position of the set [m].
    viscous_reference_frequency : float, optional
        f_ref of the viscous equivalent of the loss factors [Hz] (default: the spring set's).
    cache : dict, optional
        Keeps the reduced helices between axle boxes (they are identical).
    coil_contact : CoilContactSpec, optional
        Wire-point pairs of each spring with a unilateral coil contact (module docstring); their
        nodes' axial displacements join the Craig-Bampton interface.  None: the linear helix.

    Returns
    -------
    HelixSetItems
    """
    f_ref = viscous_reference_frequency or spring_set.viscous_reference_frequency
    y_seat = seat_height(spring_set, top_y, bottom_y)
    seat_node, seat_obj = add_mass_1d(mbs, spring_set.seat_mass, x, y_seat)
    seat_pos = mbs.AddMarker(MarkerBodyPosition(bodyNumber=seat_obj, localPosition=[0.0, 0.0, 0.0]))
    top_node, top_obj = add_mass_1d(mbs, TOP_PLATE_NODE_MASS, x, top_y)
    top_pos = mbs.AddMarker(MarkerBodyPosition(bodyNumber=top_obj, localPosition=[0.0, 0.0, 0.0]))
    mbs.AddObject(CartesianSpringDamper(markerNumbers=[top_marker, top_pos], stiffness=[0.0, BOLT_STIFFNESS, 0.0],
                                        damping=[0.0, 0.0, 0.0], offset=[0.0, 0.0, 0.0]))
    cache = {} if cache is None else cache
    helices, helix_mass = {}, 0.0
    for name in SPRING_NAMES:
        s = spring_set.spring(name)
        force = preload_share(spring_set, name)
        pairs = tuple((int(a), int(b)) for a, b in (coil_contact.pairs.get(name, ()) if coil_contact else ()))
        key = (name, pairs, coil_contact.stiffness_ratio if pairs else None)
        if key not in cache:
            nodes = sorted({n for p in pairs for n in p})
            model, red = build_helix_spring(s, force, contact_nodes=nodes)
            G, gap0, gap_x, lower = _gap_operator(model, with_nodes=True)
            contacts = None
            if pairs:
                row_of = {int(n): r for r, n in enumerate(lower)}
                rows = np.array([row_of[a] for a, _ in pairs])
                contacts = _pair_contacts(model, red, pairs, gap0[rows], rows, coil_contact.stiffness_ratio)
            cache[key] = (model, red, np.asarray((_section_force_operator(model) @ red.recovery).todense()),
                          np.asarray((G @ red.recovery).todense()), gap0, gap_x, contacts)
        model, red, smap, gmap, gap0, gap_x, contacts = cache[key]
        n_modal = red.n_coordinates - 2
        modal = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * n_modal, initialCoordinates=[0.0] * n_modal,
                                            initialCoordinates_t=[0.0] * n_modal, numberOfODE2Coordinates=n_modal))
        K, M = red.stiffness, red.mass
        q_u = unloaded_state(red, force)  # unloaded: the top plate F / k above the reference
        rigid = np.zeros(red.n_coordinates)
        rigid[:red.n_interface] = 1.0   # rigid vertical translation: every interface coordinate
        f = K @ q_u - GRAVITY * (M @ rigid)
        D = float(viscous_damping(1.0, s.loss_factor, f_ref)) * K
        obj = mbs.AddObject(ObjectGenericODE2(nodeNumbers=[seat_node, top_node, modal], massMatrix=_container(M),
                                              stiffnessMatrix=_container(K), dampingMatrix=_container(D),
                                              forceVector=list(f)))
        helix_mass += float(rigid @ M @ rigid)
        if contacts is not None:          # items per axle box, pair data shared
            contacts = HelixContacts(**{**contacts.__dict__, "objects": [], "symbolic": []})
            _add_contact_items(mbs, contacts, modal)
        helices[name] = HelixSpring(model, red, obj, modal, q_u, smap, gmap, gap0, gap_x, contacts)
    k_pad = pad_stiffness(spring_set.pad)
    c_pad = float(viscous_damping(k_pad, spring_set.pad.loss_factor, f_ref))
    pad = mbs.AddObject(CartesianSpringDamper(markerNumbers=[seat_pos, bottom_marker], stiffness=[0.0, k_pad, 0.0],
                                              damping=[0.0, c_pad, 0.0], offset=[0.0, bottom_y - y_seat, 0.0]))
    return HelixSetItems(spring_set=spring_set, helices=helices, seat_node=seat_node, top_node=top_node,
                         pad_object=pad, top_marker=top_marker, bottom_marker=bottom_marker, pad_stiffness=k_pad,
                         pad_damping=c_pad, seat_mass=spring_set.seat_mass, helix_mass=helix_mass,
                         viscous_reference_frequency=f_ref,
                         node_mass={seat_node: spring_set.seat_mass, top_node: TOP_PLATE_NODE_MASS})


# Coils that clash in the helix ride: the pairs that get a contact when a linear run closes gaps
CONTACT_SPACING_NODES = 12   # wire nodes between picked pairs along a closing arc (12 of 48 per coil: 90 deg)
# at most this many per spring: 32 cost 24 x the CPU per step of 8 (interface coordinates).  Too few for
# a closing arc of 2 coils: under crush load on corrugation the wire between the 8 points still passes
# through (outer: -4.1 mm, 209 of 313 pairs; coil_contact.min_gap_without_contact_m reports it)
MAX_CONTACT_PAIRS = 8
GAP_CHUNK = 4000             # samples per chunk of the gap evaluation (memory flat on long rides)


def min_gaps(h: HelixSpring, q_static: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """Smallest clearance of every wire-point pair one turn apart over a record [m], as a coil
    contact sees it: the reference gap plus ``gap_map`` (q_static + dq) (q_static: the ride's static
    state, which under a load other than the design preload is not the reference geometry; dq the
    motion about it)."""
    out = np.full(len(h.gap_static), np.inf)
    for a in range(0, dq.shape[0], GAP_CHUNK):
        out = np.minimum(out, (dq[a:a + GAP_CHUNK] @ h.gap_map.T).min(0))
    return h.gap_static + h.gap_map @ np.asarray(q_static) + out


def closing_contact_spec(min_gap: dict, helices: dict, stiffness_ratio: float = COIL_CONTACT_STIFFNESS_RATIO,
                         max_pairs: int = MAX_CONTACT_PAIRS) -> CoilContactSpec | None:
    """The contact pairs of a ride whose linear run closes active coils: per spring the pairs whose
    smallest gap over every recorded axle box reaches zero (``min_gap``: {(axle box, name): per
    pair}), deepest first, ``CONTACT_SPACING_NODES`` apart along the wire, at most ``max_pairs``;
    None where no active pair closes."""
    pairs = {}
    for name, h in helices.items():
        worst = np.min([g for (_, n), g in min_gap.items() if n == name], axis=0)
        picked = contact_candidates(h.model, max_pairs, min_gap=worst, min_spacing=CONTACT_SPACING_NODES, max_gap=0.0)
        if picked:
            pairs[name] = tuple((a, b) for a, b, _ in picked)
    spec = CoilContactSpec(pairs, stiffness_ratio)
    return spec if spec else None


def static_contact_spec(spring_set: SpringSet, n_pairs: int = CONTACT_PAIRS,
                        stiffness_ratio: float = COIL_CONTACT_STIFFNESS_RATIO) -> CoilContactSpec:
    """Contact pairs chosen without a ride: per spring the ``n_pairs`` smallest static gaps,
    ``CONTACT_SPACING_NODES`` apart (``block_stop="always"``)."""
    pairs = {}
    for name in SPRING_NAMES:
        model = assemble(build_helix(spring_set.spring(name), preload_share(spring_set, name)))
        pairs[name] = tuple((a, b) for a, b, _ in contact_candidates(model, n_pairs, min_spacing=CONTACT_SPACING_NODES))
    return CoilContactSpec(pairs, stiffness_ratio)
