"""Modal track substructure for the time domain (paper §3.2; docs/exudyn_notes.md §2).

Rail: a finite pinned-pinned rail of length L expanded in sine modes w(x) = sum_n q_n sin(k_n x),
k_n = n pi / L, truncated where the rail frequency with the sleepers held,
sqrt((K_n + k_p/d) / m), exceeds the cut-off.  Shear flexibility is exact in statics: each mode
carries the cross-section rotation that minimises its strain energy, which gives the
wavenumber stiffness K_n = EI k^4 / (1 + EI k^2 / kGA) (static condensation of the Timoshenko
rotation).  Rotary inertia is left out of the modal mass (so that the sleeper layer stays sparse in
the Craig-Bampton form); tests/test_track_modal.py measures what that costs against the exact
Timoshenko frequencies.

Support:
- continuous (paper Eqs. 7-8): fastener k_p/d per length to ground or, booted, to a continuous
  sleeper layer of mass M_s/d per length on k_b/d; the sleeper layer has its own sine
  coordinates r_n.  Everything is diagonal in the sine modes.
- discrete: point fasteners (and, booted, point sleeper masses) at x_j = j d.  Sleeper
  displacements are expanded in the discrete sine transform z_j = sum_m r_m sin(m pi j / J),
  J = L / d; a rail mode n aliases to exactly one DST index, so all matrices stay sparse.  Meant
  for a vehicle moving along the track (use shape_at(x(t))): a fixed wheel sees no sleeper passing.

Damping (viscous, what Exudyn integrates): one dashpot set per layer proportional to its
stiffness, D = sum_l eta_l K_l / w_ref, w_ref = 2 pi sqrt(f_1 f_2) over the damping-fit band of the
track file.  The layer's loss factor is then eta_l f / f_ref: exact at f_ref, and f_ref minimises
the rms of ln(eta_viscous / eta_l) over [f_1, f_2].  The rail's eta_r = 0.01 (on E and G alike)
and the pads' 0.25 are each kept.  track.receptance(..., damping="viscous") is the analytical
counterpart.

Maxwell damping (ride option ``--damping maxwell``; continuous support): every resilient layer l with a loss
factor is written as its deformation e_l = E_l q with stiffness matrix k_l (K_l = E_l^T k_l E_l) and
becomes a generalized Maxwell series (:mod:`metro_exudyn.parts.viscoelastic`): the equilibrium part
r_0 K_l and, per branch j, one coordinate w_lj per strain coordinate U^T e (k_l = U U^T: the
arrow-shaped k_l factors without fill-in, so each row couples to a few coordinates).  w' = s is
the branch spring's strain:

    force on q:  r_j E_l^T U s_lj,     internal:  r_j tau_j w_lj'' + r_j w_lj' + r_j tau_j w_a^2 w_lj = r_j tau_j U^T E_l q',

a regular second-order row (mass r_j tau_j; the 0.01 Hz anchor w_a only fixes w in the static
solve).  Eliminating w gives back K_l K(w)/k exactly (:meth:`LinearTrack.dynamic_stiffness` with
``damping="maxwell"``), so the frequency domain uses the very matrices Exudyn integrates.  The
stiff modes above ``track_mode_cutoff`` keep the Schur complement of the layer as spring and
dashpot (a positive split: the plain sub-blocks left an indefinite static stiffness on booted,
whose modes grew at 36-43 1/s until Newton stalled).  The rail's eta_r = 0.01 stays a dashpot
(hysteretic and viscous rail differ by <= 0.01 dB, tests/test_viscoelastic.py).

Craig-Bampton form (continuous support, fixed wheels at x_c; docs/exudyn_notes.md §2): in the rail's sine
coordinates K_qq = diag(K_n + a), a = (L/2) k_p/d, M_qq = (m L/2) I.  The constraint modes
Psi = K_qq^-1 Phi_c^T (Phi_c K_qq^-1 Phi_c^T)^-1 are expanded in STATIC_MODES sine modes, so the
static flexibility at the wheels is that of the untruncated rail (the N kept modes alone miss
~2 %).  The Ritz space is B = [the N kept modes, the nw static tails beyond them]; the tails get
coordinates of their own so that their light rail damping is not blended with the pads'.
V are the fixed-interface modes: orthonormal in null(Phi_c B), diagonalising K_qq.  With
T = [Psi, B V] the first nw coordinates are the rail displacements under the wheels, followed by
N interface coordinates.  Every matrix is a combination of T^T K_qq T = blockdiag(S^-1, diag(lambda))
and G = T^T T = [[Psi^T Psi, Psi^T B V], [., I]] (diagonal plus nw dense rows and columns), so
they stay sparse; the booted sleeper layer is transformed with the same T and stays sparse too.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from metro_exudyn.model.config import ModelError
from metro_exudyn.parts.track import SUPPORT_TYPES, Track, damping_factor, rail_damping, whole_bays
from metro_exudyn.parts.viscoelastic import ANCHOR_OMEGA, MaxwellSettings, default_maxwell_settings

# Sine modes for the Craig-Bampton constraint modes: their static flexibility at the wheels then
# misses < 1e-4 of the untruncated rail's (the residual falls as 1/N once shear dominates).
STATIC_MODES = 16384


# --- common linear-system behaviour ---------------------------------------------------------

class LinearTrack:
    """M q'' + D q' + K q = f with K = sum_l K_l and D = sum_l eta_l K_l / w_ref.

    Subclasses provide ``mass``, ``layers`` ((name, K_l, eta_l), ...), ``reference_frequency``
    [Hz] and ``shape_at(x)`` (rail displacement at x per coordinate)."""

    n_wheels = 0

    @cached_property
    def stiffness(self) -> sp.csr_matrix:
        return sp.csr_matrix(sum(k for _, k, _ in self.layers))

    @cached_property
    def damping(self) -> sp.csr_matrix:
        w_ref = 2.0 * np.pi * self.reference_frequency
        return sp.csr_matrix(sum(eta / w_ref * k for _, k, eta in self.layers))

    @property
    def n_coordinates(self) -> int:
        return self.mass.shape[0]

    @property
    def nnz(self) -> dict:
        return {"mass": self.mass.nnz, "stiffness": self.stiffness.nnz, "damping": self.damping.nnz}

    def dynamic_stiffness(self, frequency_Hz: float, damping: str = "viscous") -> sp.csc_matrix:
        """Z(w) = sum_l K_l (1 + i eta_l g(w)) - w^2 M, g as in track.damping_factor."""
        w = 2.0 * np.pi * float(frequency_Hz)
        w_ref = 2.0 * np.pi * self.reference_frequency
        z = -w**2 * self.mass.astype(complex)
        for name, k, eta in self.layers:
            mode = rail_damping(damping) if name == "rail" else damping
            z = z + complex(damping_factor(eta, np.array(w), mode, w_ref)) * k
        return sp.csc_matrix(z)

    def maxwell_system(self, settings: MaxwellSettings | None = None) -> "MaxwellTrack":
        """The track with every resilient layer as a generalized Maxwell series: the matrices with
        internal coordinates that Exudyn integrates (module docstring)."""
        if not getattr(self, "deformations", ()):
            raise ModelError("Maxwell damping needs the layers' deformation form (continuous support)")
        settings = settings or default_maxwell_settings()
        w_ref = 2.0 * np.pi * self.reference_frequency
        n = self.n_coordinates
        k_qq = sp.csr_matrix((n, n))
        d_qq = sp.csr_matrix((n, n))
        coupling, internal_rows, internal_k, internal_d, internal_m = [], [], [], [], []
        keep = np.flatnonzero(self.block_frequencies() <= settings.track_mode_cutoff_Hz)
        for (name, k_layer, eta), (e_full, k_full) in zip(self.layers, self.deformations):
            if name == "rail" or eta <= 0.0:
                k_qq = k_qq + k_layer
                d_qq = d_qq + (eta / w_ref) * k_layer
                continue
            # deformations of the coordinates below the cut-off carry the Maxwell series, the stiffer
            # modes above it (quasi-static in the band) an elastic part with a dashpot.  The split
            # k_full = S^T S + Schur keeps both parts positive: S = U^T e_k + U^-1 k_kd e_d (k_kk =
            # U U^T), Schur = k_dd - k_dk k_kk^-1 k_kd.  (The plain sub-blocks k_kk and the rest
            # left the cross terms k_kd in an indefinite rest: on booted the Maxwell track's static
            # stiffness had a negative eigenvalue, modes growing at 36-43 1/s.)
            drop = np.setdiff1d(np.arange(k_full.shape[0]), keep)
            k_full = sp.csr_matrix(k_full)
            u = _reverse_cholesky(k_full[keep][:, keep])
            x = spla.spsolve_triangular(u.tocsr(), k_full[keep][:, drop].toarray(), lower=False)
            x[np.abs(x) < 1e-14 * max(np.abs(x).max(initial=0.0), 1e-300)] = 0.0
            strain = (u.T @ e_full[keep] + sp.csr_matrix(x) @ e_full[drop]).tocsr()
            schur = k_full[drop][:, drop].toarray() - x.T @ x
            rest = e_full[drop].T @ sp.csr_matrix(schur) @ e_full[drop]
            maxwell_part = strain.T @ strain
            k_qq = k_qq + rest
            d_qq = d_qq + (eta / w_ref) * rest
            series = settings.series(eta)
            k_qq = k_qq + series.equilibrium_ratio * maxwell_part
            for r, tau in zip(series.branch_ratios, series.relaxation_times):
                # internal w with w' = s, the branch-spring strain: force r U^T s on q, and
                # r tau w'' + r w' + r tau w_a^2 w = r tau (U^T e) q'
                eye = sp.identity(strain.shape[0])
                coupling.append(r * strain.T)
                internal_rows.append(-r * tau * strain)
                internal_k.append(r * tau * ANCHOR_OMEGA**2 * eye)
                internal_d.append(r * eye)
                internal_m.append(r * tau * eye)
        stiffness = sp.block_diag([k_qq, sp.block_diag(internal_k)])
        damping = sp.bmat([[d_qq, sp.hstack(coupling)], [sp.vstack(internal_rows), sp.block_diag(internal_d)]])
        mass = sp.block_diag([self.mass, sp.block_diag(internal_m)])
        return MaxwellTrack(base=self, settings=settings, mass=sp.csr_matrix(mass),
                            stiffness=sp.csr_matrix(stiffness), damping=sp.csr_matrix(damping))

    def frf(self, frequency_Hz, forces: np.ndarray, responses: np.ndarray, damping: str = "viscous") -> np.ndarray:
        """responses^T Z(w)^-1 forces for each frequency: shape (n_f, n_responses, n_forces)."""
        b = np.asarray(forces, dtype=complex).reshape(self.n_coordinates, -1)
        c = np.asarray(responses, dtype=float).reshape(self.n_coordinates, -1)
        f = np.atleast_1d(np.asarray(frequency_Hz, dtype=float))
        out = np.empty((len(f), c.shape[1], b.shape[1]), dtype=complex)
        for i, fi in enumerate(f):
            out[i] = c.T @ spla.splu(self.dynamic_stiffness(fi, damping)).solve(b)
        return out

    def receptance(self, frequency_Hz, x_force: float, x_response, damping: str = "viscous") -> np.ndarray:
        """Rail displacement at x_response per unit force at x_force [m/N] from the very matrices
        handed to Exudyn; shape (n_f,) or (n_f, len(x_response))."""
        phi_f = self.shape_at(float(x_force))
        scalar = np.ndim(x_response) == 0
        phi_r = self.shape_at(np.atleast_1d(x_response)).T
        h = self.frf(frequency_Hz, phi_f, phi_r, damping)[:, :, 0]
        return h[:, 0] if scalar else h


# --- plain modal form -----------------------------------------------------------------------

def _wavenumbers(track: Track, length: float, cutoff_Hz: float) -> np.ndarray:
    """k_n = n pi / L of all sine modes whose rail frequency (sleepers held) is below the cut-off."""
    rail = track.rail
    s = track.fastener.stiffness / track.sleeper_spacing
    w_cut = 2.0 * np.pi * cutoff_Hz
    n_try = 64
    while True:
        k = np.arange(1, n_try + 1) * np.pi / length
        w = np.sqrt((_bending(rail, k) + s) / rail.mass_per_length)
        if w[-1] > w_cut:
            k = k[w <= w_cut]
            if len(k) == 0:
                raise ModelError(f"{track.source}: modal.cutoff_frequency: {cutoff_Hz:g} Hz is below the first "
                                 f"rail mode ({w[0] / (2 * np.pi):.1f} Hz)")
            return k
        n_try *= 2


def _bending(rail, k: np.ndarray) -> np.ndarray:
    """Wavenumber bending stiffness with shear flexibility, EI k^4 / (1 + EI k^2 / kGA) [N/m^2]."""
    EI = rail.bending_stiffness
    return EI * k**4 / (1.0 + EI * k**2 / rail.shear_stiffness)


def _alias_matrix(n_modes: int, bays: int) -> sp.csr_matrix:
    """A with sin(n pi j / J) = sum_m A[m, n] sin(m pi j / J) at the sleepers j = 1..J-1."""
    rows, cols, vals = [], [], []
    for n in range(1, n_modes + 1):
        r = n % (2 * bays)
        if 0 < r < bays:
            rows.append(r - 1)
            cols.append(n - 1)
            vals.append(1.0)
        elif bays < r:
            rows.append(2 * bays - r - 1)
            cols.append(n - 1)
            vals.append(-1.0)
    return sp.csr_matrix((vals, (rows, cols)), shape=(bays - 1, n_modes))


def _continuous_layers(track: Track, length: float, kt, g):
    """Mass and layers of a continuously supported rail from T^T K_qq T (kt) and T^T T (g)."""
    half = 0.5 * length
    d = track.sleeper_spacing
    rail = track.rail
    a = half * track.fastener.stiffness / d
    mass_rail = half * rail.mass_per_length * g
    eye = sp.identity(g.shape[0], format="csr")
    if not track.two_layer:
        layers = (("rail", kt - a * g, rail.loss_factor), ("fastener", a * g, track.fastener.loss_factor))
        return mass_rail, layers, ((eye, kt - a * g), (eye, a * g))
    b = half * track.boot.stiffness / d
    mu = half * track.sleeper_mass / d
    zero = sp.csr_matrix(g.shape)
    mass = sp.bmat([[mass_rail, None], [None, mu * g]])
    layers = (("rail", sp.bmat([[kt - a * g, None], [None, zero]]), rail.loss_factor),
              ("fastener", a * sp.bmat([[g, -g], [-g, g]]), track.fastener.loss_factor),
              ("boot", b * sp.bmat([[zero, None], [None, g]]), track.boot.loss_factor))
    # deformations E q: rail bending (rail block), pad compression (rail - sleeper), boot (sleeper)
    deformations = ((sp.hstack([eye, zero]), kt - a * g), (sp.hstack([eye, -eye]), a * g),
                    (sp.hstack([zero, eye]), b * g))
    return mass, layers, deformations


def _reverse_cholesky(k: sp.spmatrix) -> sp.csr_matrix:
    """Upper-triangular U with k = U U^T (Cholesky of the reversed matrix).  The layer matrices
    are arrow-shaped (diagonal plus dense rows and columns of the nw wheel coordinates first), so
    eliminating from the end leaves no fill-in: U has the sparsity of k's upper triangle, and the
    Maxwell internal coordinates in the strain U^T e q couple to a handful of coordinates each."""
    dense = k.toarray()
    n = dense.shape[0]
    rev = np.arange(n)[::-1]
    lower = np.linalg.cholesky(dense[np.ix_(rev, rev)])
    u = lower[np.ix_(rev, rev)]
    u[np.abs(u) < 1e-14 * np.abs(u).max()] = 0.0
    return sp.csr_matrix(u)


def _csr_layers(mass, layers, deformations=()):
    return (sp.csr_matrix(mass), tuple((n, sp.csr_matrix(k), eta) for n, k, eta in layers),
            tuple((sp.csr_matrix(e), sp.csr_matrix(k)) for e, k in deformations))


@dataclass(frozen=True, eq=False)
class ModalTrack(LinearTrack):
    """Sine-mode track substructure; coordinates [rail q_n (N), sleeper layer (booted only)]."""

    track: Track
    length: float
    support: str
    wavenumbers: np.ndarray
    mass: sp.csr_matrix
    layers: tuple
    n_sleeper: int
    deformations: tuple = ()        # (E_l, k_l) per layer, K_l = E_l^T k_l E_l (continuous support)

    @classmethod
    def from_track(cls, track: Track, rail_length: float | None = None, cutoff_frequency: float | None = None,
                   support: str | None = None) -> "ModalTrack":
        """Build from a track; rail length [m], cut-off [Hz] and support default to its [modal] table."""
        length = float(rail_length or track.modal.rail_length)
        support = support or track.modal.support
        if support not in SUPPORT_TYPES:
            raise ValueError(f"support must be one of {SUPPORT_TYPES}, got {support!r}")
        k = _wavenumbers(track, length, float(cutoff_frequency or track.modal.cutoff_frequency))
        half = 0.5 * length
        n = len(k)
        if support == "continuous":
            a = half * track.fastener.stiffness / track.sleeper_spacing
            mass, layers, deformations = _continuous_layers(
                track, length, sp.diags(half * _bending(track.rail, k) + a), sp.identity(n))
            n_sleeper = n if track.two_layer else 0
        else:
            deformations = ()
            bays = whole_bays(length, track.sleeper_spacing)
            alias = _alias_matrix(n, bays)
            scale = 0.5 * bays  # sum_j sin(m pi j/J) sin(m' pi j/J) = (J/2) delta
            rail_layer = ("rail", sp.diags(half * _bending(track.rail, k)), track.rail.loss_factor)
            kp = track.fastener.stiffness * scale
            if not track.two_layer:
                mass = half * track.rail.mass_per_length * sp.identity(n)
                layers = (rail_layer, ("fastener", kp * (alias.T @ alias), track.fastener.loss_factor))
                n_sleeper = 0
            else:
                eye = sp.identity(bays - 1)
                mass = sp.block_diag([half * track.rail.mass_per_length * sp.identity(n),
                                      track.sleeper_mass * scale * eye])
                layers = (("rail", sp.block_diag([rail_layer[1], sp.csr_matrix((bays - 1, bays - 1))]),
                           track.rail.loss_factor),
                          ("fastener", kp * sp.bmat([[alias.T @ alias, -alias.T], [-alias, eye]]),
                           track.fastener.loss_factor),
                          ("boot", track.boot.stiffness * scale * sp.block_diag([sp.csr_matrix((n, n)), eye]),
                           track.boot.loss_factor))
                n_sleeper = bays - 1
        mass, layers, deformations = _csr_layers(mass, layers, deformations)
        return cls(track=track, length=length, support=support, wavenumbers=k, mass=mass, layers=layers,
                   n_sleeper=n_sleeper, deformations=deformations)

    @property
    def reference_frequency(self) -> float:
        return self.track.modal.reference_frequency

    def block_frequencies(self) -> np.ndarray:
        """Frequency [Hz] of each coordinate of one layer block: the sine modes' rail frequency
        with the sleepers held, sqrt((K_n + k_p / d) / m)."""
        t = self.track
        w2 = (_bending(t.rail, self.wavenumbers) + t.fastener.stiffness / t.sleeper_spacing) / t.rail.mass_per_length
        return np.sqrt(w2) / (2.0 * np.pi)

    @property
    def n_modes(self) -> int:
        """Number of rail sine modes N."""
        return len(self.wavenumbers)

    def rail_shapes(self, x) -> np.ndarray:
        """sin(k_n x): shape (N,) for scalar x, (len(x), N) otherwise."""
        return np.sin(np.multiply.outer(np.asarray(x, dtype=float), self.wavenumbers))

    def shape_at(self, x) -> np.ndarray:
        """Rail displacement at x per coordinate, Phi(x) (zero on sleeper coordinates): the load
        vector of a force at x is Phi(x)^T F, the rail displacement Phi(x) q."""
        phi = self.rail_shapes(x)
        return np.concatenate([phi, np.zeros(phi.shape[:-1] + (self.n_coordinates - self.n_modes,))], axis=-1)

    def centred(self, wheel_x) -> np.ndarray:
        """Positions on this rail [m] of a wheel group (positions relative to each other) centred on it."""
        x = np.asarray(wheel_x, dtype=float)
        return 0.5 * self.length + x - 0.5 * (x.min() + x.max())

    def craig_bampton(self, wheel_x) -> "CraigBamptonTrack":
        """Craig-Bampton form whose first len(wheel_x) coordinates are the rail displacements at
        wheel_x (positions on this rail, 0 < x < L); continuous support only."""
        if self.support != "continuous":
            raise ModelError("the Craig-Bampton (fixed-wheel) form needs continuous support: on discrete "
                             "supports a fixed wheel sees no sleeper passing; use shape_at(x(t)) for moving wheels")
        x = np.asarray(wheel_x, dtype=float)
        if x.ndim != 1 or len(x) == 0 or np.any(x <= 0) or np.any(x >= self.length) \
                or len(np.unique(x)) != len(x) or len(x) >= self.n_modes:
            raise ModelError(f"wheel positions {x.tolist()} must be distinct, inside the rail (0, {self.length:g}) m "
                             f"and fewer than the {self.n_modes} modes")
        nw, n = len(x), self.n_modes
        half = 0.5 * self.length
        a = half * self.track.fastener.stiffness / self.track.sleeper_spacing
        # constraint modes Psi from the (practically) untruncated rail: exact static flexibility at the wheels
        k_static = np.arange(1, max(STATIC_MODES, n) + 1) * np.pi / self.length
        kd = half * _bending(self.track.rail, k_static) + a
        phi_c = np.sin(np.multiply.outer(x, k_static))
        kinv_phi = phi_c.T / kd[:, None]
        s_inv = np.linalg.inv(phi_c @ kinv_phi)
        psi = kinv_phi @ s_inv
        # Ritz space B = [the N kept modes, the static tails beyond them (orthonormal)]: the tails get
        # coordinates of their own, so their light rail damping is not blended with the pad's
        tail = np.linalg.qr(kinv_phi[n:])[0]
        phi_b = np.hstack([phi_c[:, :n], phi_c[:, n:] @ tail])
        k_b = np.zeros((n + nw, n + nw))
        k_b[np.arange(n), np.arange(n)] = kd[:n]
        k_b[n:, n:] = tail.T @ (kd[n:, None] * tail)
        # fixed-interface modes: orthonormal in null(Phi_c B), diagonalising K_qq (M_qq is a multiple of I)
        q, _ = np.linalg.qr(phi_b.T, mode="complete")
        qn = q[:, nw:]
        lam, e = np.linalg.eigh(qn.T @ k_b @ qn)
        v = qn @ e
        psi_v = psi[:n].T @ v[:n] + (psi[n:].T @ tail) @ v[n:]
        kt = sp.bmat([[sp.csr_matrix(0.5 * (s_inv + s_inv.T)), None], [None, sp.diags(lam)]])
        g = sp.bmat([[sp.csr_matrix(psi.T @ psi), sp.csr_matrix(psi_v)],
                     [sp.csr_matrix(psi_v.T), sp.identity(n)]])
        mass, layers, deformations = _csr_layers(*_continuous_layers(self.track, self.length, kt, g))
        return CraigBamptonTrack(modal=self, wheel_x=x, static_wavenumbers=k_static, constraint_modes=psi,
                                 tails=tail, interface_modes=v, mass=mass, layers=layers,
                                 deformations=deformations)


@dataclass(frozen=True, eq=False)
class CraigBamptonTrack(LinearTrack):
    """Craig-Bampton track: coordinates [rail under wheels (nw), rail fixed-interface modes,
    (booted) sleeper layer under wheels (nw), sleeper fixed-interface modes]."""

    modal: ModalTrack
    wheel_x: np.ndarray
    static_wavenumbers: np.ndarray  # sine modes the constraint modes are expanded in (>= the rail's N)
    constraint_modes: np.ndarray    # Psi over static_wavenumbers, one column per wheel
    tails: np.ndarray               # static tails beyond the N kept modes (orthonormal), nw columns
    interface_modes: np.ndarray     # V over [N kept modes, tails], N columns
    mass: sp.csr_matrix
    layers: tuple
    deformations: tuple = ()        # (E_l, k_l) per layer, K_l = E_l^T k_l E_l

    @property
    def reference_frequency(self) -> float:
        return self.modal.reference_frequency

    @property
    def n_wheels(self) -> int:
        return len(self.wheel_x)

    def block_frequencies(self) -> np.ndarray:
        """Frequency [Hz] of each coordinate of one layer block: 0 for the rail under the wheels
        (always kept), the fixed-interface mode's rail frequency with the sleepers held,
        sqrt(lambda / (m L / 2)), for the others."""
        t = self.modal.track
        nb = self.n_wheels + self.modal.n_modes
        kt = (self.layers[0][1] + self.layers[1][1])[:nb, :nb]   # rail + fastener = T^T K_qq T
        lam = kt.diagonal()[self.n_wheels:]
        f = np.sqrt(np.clip(lam, 0.0, None) / (0.5 * self.modal.length * t.rail.mass_per_length)) / (2.0 * np.pi)
        return np.concatenate([np.zeros(self.n_wheels), f])

    def shape_at(self, x) -> np.ndarray:
        """Rail displacement at x per Craig-Bampton coordinate ([sin(k x) Psi, sin(k x) V], zero on
        sleeper coordinates)."""
        sines = np.sin(np.multiply.outer(np.asarray(x, dtype=float), self.static_wavenumbers))
        n = self.modal.n_modes
        ritz = np.concatenate([sines[..., :n], sines[..., n:] @ self.tails], axis=-1)
        phi = np.concatenate([sines @ self.constraint_modes, ritz @ self.interface_modes], axis=-1)
        return np.concatenate([phi, np.zeros(phi.shape[:-1] + (self.n_coordinates - phi.shape[-1],))], axis=-1)

    def wheel_receptance(self, frequency_Hz, damping: str = "viscous") -> np.ndarray:
        """Rail receptance matrix at the wheels, shape (n_f, nw, nw) [m/N]."""
        e = np.zeros((self.n_coordinates, self.n_wheels))
        e[np.arange(self.n_wheels), np.arange(self.n_wheels)] = 1.0
        return self.frf(frequency_Hz, e, e, damping)


@dataclass(frozen=True, eq=False)
class MaxwellTrack:
    """A track whose resilient layers are generalized Maxwell series: coordinates [the base
    track's, the massless internal coordinates of every layer and branch]."""

    base: LinearTrack
    settings: MaxwellSettings
    mass: sp.csr_matrix
    stiffness: sp.csr_matrix
    damping: sp.csr_matrix

    @property
    def n_coordinates(self) -> int:
        return self.mass.shape[0]

    @property
    def n_internal(self) -> int:
        return self.n_coordinates - self.base.n_coordinates

    @property
    def n_wheels(self) -> int:
        return self.base.n_wheels

    @property
    def nnz(self) -> dict:
        return {"mass": self.mass.nnz, "stiffness": self.stiffness.nnz, "damping": self.damping.nnz}

    def shape_at(self, x) -> np.ndarray:
        phi = self.base.shape_at(x)
        return np.concatenate([phi, np.zeros(phi.shape[:-1] + (self.n_internal,))], axis=-1)

    def wheel_receptance(self, frequency_Hz) -> np.ndarray:
        """Rail receptance at the wheels from the matrices with internal coordinates [m/N],
        shape (n_f, nw, nw): must equal base.wheel_receptance(f, "maxwell")."""
        nw = self.n_wheels
        e = np.zeros((self.n_coordinates, nw))
        e[np.arange(nw), np.arange(nw)] = 1.0
        f = np.atleast_1d(np.asarray(frequency_Hz, dtype=float))
        out = np.empty((len(f), nw, nw), dtype=complex)
        for i, fi in enumerate(f):
            w = 2.0 * np.pi * fi
            z = sp.csc_matrix(self.stiffness + 1j * w * self.damping - w**2 * self.mass)
            out[i] = spla.splu(z).solve(e.astype(complex))[:nw]
        return out


# --- Exudyn ---------------------------------------------------------------------------------

def add_to_exudyn(mbs, system: LinearTrack):
    """Add the track as NodeGenericODE2 + ObjectGenericODE2 with sparse matrices.

    Returns (node_number, [MarkerNodeCoordinate per wheel]): for a CraigBamptonTrack marker i
    is the rail displacement under wheel i (plain ModalTrack: no markers).  The caller must use
    the sparse solver, ``ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse``: dense
    matrices make every residual O(n^2) (docs/exudyn_notes.md §1)."""
    import exudyn as exu
    import exudyn.itemInterface as eii

    def container(matrix):
        mc = exu.MatrixContainer()
        mc.SetWithSparseMatrix(sp.csr_matrix(matrix), useDenseMatrix=False)
        return mc

    n = system.n_coordinates
    node = mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=[0.0] * n, initialCoordinates=[0.0] * n,
                                           initialCoordinates_t=[0.0] * n, numberOfODE2Coordinates=n))
    mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[node], massMatrix=container(system.mass),
                                        stiffnessMatrix=container(system.stiffness),
                                        dampingMatrix=container(system.damping),
                                        visualization=eii.VObjectGenericODE2(show=False)))
    markers = [mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=i))
               for i in range(system.n_wheels)]
    return node, markers
