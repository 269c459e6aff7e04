"""Loss-factor connectors of the vehicle as generalized Maxwell series, in one Exudyn object.

The series (:mod:`metro_exudyn.parts.viscoelastic`) K(w) = k (r_0 + sum_j r_j i w tau_j /
(1 + i w tau_j)) between an upper point a and a lower point b:

    a --[r_0 k]------------------------------ b     equilibrium spring: an ordinary connector of
                                                     the vehicle (carries the static load)
    a --[r_j k]-- z_j --[dashpot r_j k tau_j]-- b    one branch per j, z_j the inner point

The branches of every connector go into one ``ObjectGenericODE2`` over a ``NodeGenericODE2`` of
branch coordinates and the vehicle nodes they act on (their vertical displacement is linear in
the node coordinates: y + x_local phi for a body point, as in the frequency domain's maps).  Each
branch is carried as w_j with w_j' = s_j, the stretch of its spring r_j k: the branch force
r_j k s_j acts along the connector's deformation d = b - a, and c_j s_j' + k_j s_j = c_j d'
becomes the regular second-order row

    c_j w_j'' + k_j w_j' + c_j w_a^2 w_j = c_j d q'

(mass c_j, so the generalised-alpha integrator sees no massless row; the 0.01 Hz anchor w_a only
keeps w_j defined in the static solve).  Written with z_j, the massless inner point, the
first-order rows made generalised-alpha's velocities and accelerations of z_j grow without bound
(x8 every 0.05 s on booted), until Newton stalled.  One object instead of a connector and a mass
per branch: 108 small Exudyn items for the default vehicle cost as much per step as the whole
modal track (measured).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from metro_exudyn.parts.viscoelastic import ANCHOR_OMEGA, MaxwellSeries


@dataclass
class MaxwellBranches:
    """Maxwell branches collected while a model is built, added to Exudyn at once.

    A point is given as terms ((node, node coordinate, weight), ...): its vertical displacement
    (or rotation) is sum weight * q[node, coordinate]."""

    branches: list = field(default_factory=list)   # (upper terms, lower terms, k_j, c_j)
    node: int | None = None                        # NodeGenericODE2 of the branch coordinates w_j
    object: int | None = None

    def add(self, upper, lower, stiffness: float, series: MaxwellSeries) -> list[int]:
        """Register the branches of one connector of nominal stiffness k; returns their indices
        (inner coordinate numbers).  The caller adds the equilibrium spring r_0 k itself."""
        _, kj, cj = series.spring_and_dashpot(stiffness)
        first = len(self.branches)
        for k, c in zip(kj, cj):
            self.branches.append((tuple(upper), tuple(lower), float(k), float(c)))
        return list(range(first, len(self.branches)))

    def __len__(self) -> int:
        return len(self.branches)

    def add_to_exudyn(self, mbs, coordinates_per_node) -> int | None:
        """Add the inner-point node and the one object (before Assemble).  ``coordinates_per_node``
        maps each vehicle node used to its number of ODE2 coordinates."""
        import exudyn as exu
        import exudyn.itemInterface as eii
        if not self.branches:
            return None
        n_int = len(self.branches)
        coordinates_per_node = {int(nd): c for nd, c in coordinates_per_node.items()}
        used = sorted({int(t[0]) for b in self.branches for t in (*b[0], *b[1])})
        offset, col = {}, n_int
        for nd in used:
            offset[nd] = col
            col += coordinates_per_node[nd]
        n = col
        M = sp.lil_matrix((n, n))
        K = sp.lil_matrix((n, n))
        D = sp.lil_matrix((n, n))
        for j, (upper, lower, k, c) in enumerate(self.branches):
            d = np.zeros(n)   # the connector's deformation b - a
            for nd, ic, w in upper:
                d[offset[int(nd)] + ic] -= w
            for nd, ic, w in lower:
                d[offset[int(nd)] + ic] += w
            cols = np.flatnonzero(d)
            # w_j' = s_j, the branch spring's stretch: force k s_j along d, and
            # c w_j'' + k w_j' + c w_a^2 w_j = c d q'   (c s' + k s = c d', the anchor w_a: statics)
            M[j, j] = c
            K[j, j] = c * ANCHOR_OMEGA**2
            D[j, j] = k
            for col in cols:
                D[col, j] += k * d[col]
                D[j, col] -= c * d[col]

        def container(matrix):
            mc = exu.MatrixContainer()
            mc.SetWithSparseMatrix(sp.csr_matrix(matrix), useDenseMatrix=False)
            return mc

        self.node = mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=[0.0] * n_int,
                                                    initialCoordinates=[0.0] * n_int,
                                                    initialCoordinates_t=[0.0] * n_int,
                                                    numberOfODE2Coordinates=n_int))
        self.object = mbs.AddObject(eii.ObjectGenericODE2(
            nodeNumbers=[self.node, *used], massMatrix=container(M),
            stiffnessMatrix=container(K), dampingMatrix=container(D),
            visualization=eii.VObjectGenericODE2(show=False)))
        return self.object

    def coordinate_index(self, mbs, branch: int) -> int:
        """ODE2 index of a branch's coordinate w_j (after Assemble; its velocity is the spring stretch)."""
        return mbs.GetNodeODE2Index(self.node) + branch
