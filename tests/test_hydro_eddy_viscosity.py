"""The eddy-viscosity stresses of eqs. 14-15 in their corrected, symmetric form.

The printed T_jk (see the errata page) is dimensionally wrong; the model uses
T_jk = eps (dq_j/dx_k + dq_k/dx_j). These tests pin that choice on linear discharge fields,
where the P1 element gradients are exact and the weak form can be written out by hand:
a rigid rotation of the discharge carries no stress at all (it would under a Laplacian
eps grad q), and a pure strain carries exactly 2 eps times its rate.
"""

import numpy as np
import pytest

from riverice.hydro.fem import FiniteElementShallowWater
from riverice.hydro.generators import rectangle_mesh

EPS = 0.7  # m^2/s


def _model():
    mesh = rectangle_mesh(60.0, 30.0, 6, 3, bed=lambda x, y: 0.01 * x - 0.02 * y)
    model = FiniteElementShallowWater(
        mesh, 2.0, eddy_viscosity=EPS, stabilisation=0.0, inflow_discharge=10.0,
        outflow_stage=2.0, backend="numpy",
    )
    return mesh, model


def _diffusive_momentum(model, qx, qy):
    """The lagged weak-form momentum terms (n, 2), m^2/s^2, for a discharge (qx, qy)."""
    n = model.mesh.n_nodes
    eta = np.full(n, 2.0)
    inv = np.full(n, 0.5)
    lag = (eta, qx, qy)
    state = model._ice_state(eta)
    _, diffusive = model._spatial_terms_numpy(eta, qx, qy, qx, qy, inv, lag, state)
    return diffusive[:, 1:]


def _weak_divergence_by_hand(mesh, txx, txy, tyy):
    """-(1/A_i) sum_e A_e T . grad(phi_i) for a constant stress tensor, lumped area A_i."""
    n = mesh.n_nodes
    out = np.zeros((n, 2))
    lumped = np.zeros(n)
    for tri in mesh.triangles:
        p = mesh.nodes[tri]
        d = np.array([[p[1, 0] - p[0, 0], p[2, 0] - p[0, 0]],
                      [p[1, 1] - p[0, 1], p[2, 1] - p[0, 1]]])
        area = 0.5 * abs(np.linalg.det(d))
        # gradients of the three linear basis functions: rows of inv(d)^T applied to
        # the reference gradients (-1,-1), (1,0), (0,1)
        g = np.array([[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]]) @ np.linalg.inv(d)
        for k, i in enumerate(tri):
            out[i, 0] -= area * (txx * g[k, 0] + txy * g[k, 1])
            out[i, 1] -= area * (txy * g[k, 0] + tyy * g[k, 1])
            lumped[i] += area / 3.0
    return out / lumped[:, None]


def test_a_rigid_rotation_of_the_discharge_carries_no_eddy_stress():
    mesh, model = _model()
    x, y = mesh.nodes.T
    omega = 0.05  # 1/s
    terms = _diffusive_momentum(model, -omega * (y - 15.0), omega * (x - 30.0))
    assert np.abs(terms).max() < 1e-13


@pytest.mark.parametrize("a, b, c", [(0.02, 0.0, 0.0), (0.0, 0.03, 0.0), (0.01, -0.04, 0.025)])
def test_a_linear_discharge_gives_the_symmetric_stress(a, b, c):
    """q = (a x + b y, c x - a y): T_xx = 2 eps a, T_xy = eps (b + c), T_yy = -2 eps a."""
    mesh, model = _model()
    x, y = mesh.nodes.T
    terms = _diffusive_momentum(model, a * x + b * y, c * x - a * y)
    expected = _weak_divergence_by_hand(mesh, 2 * EPS * a, EPS * (b + c), -2 * EPS * a)
    np.testing.assert_allclose(terms, expected, rtol=1e-12, atol=1e-15)
    assert np.abs(expected).max() > 1e-4  # the stress is felt at the boundary nodes
