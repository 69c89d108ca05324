"""Write the tutorial notebooks (``tutorials/*.ipynb``) from the cell sources below.

The notebooks are generated, so that their text and code are reviewable here as plain
Python, and stored without outputs (the docs render them executed; the test suite runs
them). Regenerate after editing::

    python tutorials/_build_notebooks.py

A notebook is written only when every module it ``requires`` can be imported: a tutorial
about a part of riverice that is not written yet is not produced at all rather than
produced broken.
"""

from __future__ import annotations

import copy
import importlib
import sys
from pathlib import Path

import nbformat

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def md(text: str) -> nbformat.NotebookNode:
    """A markdown cell (leading/trailing blank lines stripped)."""
    return nbformat.v4.new_markdown_cell(text.strip("\n"))


def code(text: str) -> nbformat.NotebookNode:
    """A code cell (leading/trailing blank lines stripped)."""
    return nbformat.v4.new_code_cell(text.strip("\n"))


SETUP = code(
    """
import matplotlib.pyplot as plt
import numpy as np

plt.rcParams["figure.figsize"] = (7, 4)
"""
)


# ---------------------------------------------------------------------------------------
# 1. Kernels and SPH interpolation
# ---------------------------------------------------------------------------------------

KERNELS = [
    md(
        r"""
# 1. Kernels and SPH interpolation

SPH replaces a field by a weighted sum over nearby parcels. The weight is the
**kernel** $W(r, l)$, a bump of width set by the **smoothing length** $l$ that
integrates to one. The paper (Shen, Su & Liu 2000) uses the Gaussian of eq. 17,

$$W(r, l) = \frac{1}{\pi l^2} e^{-r^2/l^2},$$

and estimates a field $f$ at a point from the parcels $j$ by eq. 16 (with the sum over
$j$ -- the paper prints $\sum_i$, see the errata page):

$$\tilde f(\mathbf r) = \sum_j f_j \frac{m_j}{M_j} W(\mathbf r - \mathbf r_j, l).$$

In this notebook: the kernels riverice offers, their normalisation, the lattice sum of
eq. 45, and interpolation of a field and of a velocity gradient.
"""
    ),
    SETUP,
    code(
        """
import riverice.kernels as kernels

print(kernels.available())
"""
    ),
    md(
        r"""
## The kernels side by side

Each kernel has a `support` in units of $l$: beyond `support * l` it is zero. The
Gaussian is truncated by the paper's square $4l \times 4l$ window (`window="square"`),
so its radial support reaches the window corners at $2\sqrt2\,l$.
"""
    ),
    code(
        """
l = 1.0
r = np.linspace(0, 3.2, 400)
for name in kernels.available():
    k = kernels.get(name)()
    plt.plot(r, k.w(r, l) * np.pi * l**2, label=f"{name} (support {k.support:.2f} l)")
plt.xlabel("r / l")
plt.ylabel("W  (units of 1 / (pi l^2))")
plt.legend(fontsize=8)
plt.title("Smoothing kernels at equal smoothing length");
"""
    ),
    md(
        r"""
## Does each kernel integrate to one?

In two dimensions $\int W\,dA = \int_0^\infty W(r)\,2\pi r\,dr$. A truncated Gaussian
misses the tail outside its window; `truncation_error()` states by how much.
"""
    ),
    code(
        """
r = np.linspace(0, 4.0, 400_001)
for name in kernels.available():
    k = kernels.get(name)()
    if getattr(k, "window", "circle") == "square":
        # midpoint rule over the square window |x|, |y| <= 2 l
        edges = np.linspace(-2, 2, 1001)
        x = 0.5 * (edges[1:] + edges[:-1])
        X, Y = np.meshgrid(x, x)
        integral = k.value(X, Y, np.hypot(X, Y), l).sum() * (x[1] - x[0]) ** 2
    else:
        integral = np.trapezoid(k.w(r, l) * 2 * np.pi * r, r)
    print(f"{name:22s} integral = {integral:.6f}   1 - stated truncation error = "
          f"{1 - k.truncation_error():.6f}")
"""
    ),
    md(
        r"""
## Eq. 45: the lattice sum

Put parcels on a square lattice of spacing $\Delta x = l$ (the paper's choice
$l = \sqrt{\Delta A}$) and compute the mass density of the middle parcel with eq. 18,
$M_k = \sum_j m_j W_{kj}$. With a unit mass density everywhere ($m_j = \Delta A$) the
exact answer is 1. The paper's square window gives 0.999928; a circular cut at $r < 2l$
keeps fewer neighbours.
"""
    ),
    code(
        """
from riverice.neighbours import get as get_search
from riverice.sph import mass_density, pair_geometry

n = 11
g = np.arange(n) * l
X, Y = np.meshgrid(g, g)
positions = np.column_stack([X.ravel(), Y.ravel()])
mass = np.full(len(positions), l * l)        # m = Delta A * M with M = 1
middle = (n // 2) * n + n // 2

search = get_search("brute-force")()
for name in ["gaussian", "gaussian_circle"]:
    k = kernels.get(name)()
    radius = k.search_radius(np.full(len(positions), l))
    pairs = search.pairs(positions, radius, window=k.window)
    geom = pair_geometry(positions, l, pairs, k)
    M = mass_density(mass, geom)
    print(f"{name:16s} window={k.window:6s}  M at the middle parcel = {M[middle]:.6f}")
"""
    ),
    md(
        r"""
A free-drifting ice field at concentration $N_{max}$ summed with the circular cut would
come out about 4 % below $N_{max}$. The window shape matters.

## Interpolating a field, and a velocity gradient

Now scatter parcels irregularly (a jittered lattice), give them a smooth field, and
compare the SPH estimate with the exact values. Then give them a *linear* velocity field
$u = a x + b y$, $v = c x + d y$ and let eqs. 25--28 recover the gradient.
"""
    ),
    code(
        """
from riverice.sph import interpolate, velocity_gradient

rng = np.random.default_rng(1)
n, h = 40, 10.0                                    # 40 x 40 parcels, 10 m apart
jitter = 0.2                                       # random shift, in units of h
g = (np.arange(n) + 0.5) * h
X, Y = np.meshgrid(g, g)
positions = np.column_stack([X.ravel(), Y.ravel()])
positions += rng.uniform(-jitter, jitter, (n * n, 2)) * h
mass = np.full(n * n, h * h)
l = np.full(n * n, h)

kernel = kernels.get("gaussian")()
pairs = get_search("kdtree")().pairs(positions, kernel.search_radius(l), window=kernel.window)
geom = pair_geometry(positions, l, pairs, kernel)
M = mass_density(mass, geom)

L = n * h
f = np.sin(2 * np.pi * positions[:, 0] / L) * np.cos(2 * np.pi * positions[:, 1] / L)
f_sph = interpolate(f, mass, M, geom)

interior = np.all((positions > 4 * h) & (positions < L - 4 * h), axis=1)
err = f_sph[interior] - f[interior]
print(f"{len(pairs)} pairs; away from the edges the interpolation error is "
      f"{np.sqrt(np.mean(err**2)):.4f} (RMS), {np.abs(err).max():.4f} (largest)")

fig, ax = plt.subplots(1, 2, figsize=(10, 4))
ax[0].scatter(*positions.T, c=f, s=8, cmap="RdBu_r")
ax[0].set_title("field f at the parcels")
sc = ax[1].scatter(*positions.T, c=f_sph - f, s=8, cmap="PuOr")
ax[1].set_title("SPH estimate minus f")
fig.colorbar(sc, ax=ax[1])
for a in ax:
    a.set_aspect("equal")
"""
    ),
    code(
        """
a, b, c, d = 1e-3, -2e-4, 5e-4, -1e-3             # 1/s
velocity = np.column_stack([a * positions[:, 0] + b * positions[:, 1],
                            c * positions[:, 0] + d * positions[:, 1]])
rates = velocity_gradient(velocity, mass, M, geom)
for name, exact, est in [("du/dx", a, rates.dudx), ("du/dy", b, rates.dudy),
                         ("dv/dx", c, rates.dvdx), ("dv/dy", d, rates.dvdy)]:
    print(f"{name}: exact {exact:+.2e}, SPH median {np.median(est[interior]):+.3e}, "
          f"spread {np.std(est[interior]):.1e} 1/s")
"""
    ),
    md(
        r"""
The gradient comes out about 9 % low. On a perfect lattice (`jitter = 0`) the same
sum is within about 0.5 % for this kernel: the difference form of eqs. 25--28 is exact for
a linear field only when $\sum_j \frac{m_j}{M_j}(x_j - x_k)\,\partial W_{kj}/\partial x_k = 1$,
and disorder breaks that. Water drag and the viscosity do not care much about a few per
cent; a *corrected* gradient (dividing by that sum, exercise 5) removes it.

Near the edges the kernel is cut by the end of the ice: that is where boundary
treatments (tutorial 4) come in.

The gallery page *Kernels: SPH interpolation error against resolution* repeats this
test for every kernel and several resolutions.

## Exercises

1. Halve and double the smoothing length (`l = 0.5 h`, `l = 2 h`) in the interpolation
   cell. How do the interpolation error and the spread of the velocity gradient change,
   and why do they move in opposite directions?
2. Repeat the lattice sum of eq. 45 with the circular Gaussian truncated at `2.5 l`
   (`kernels.get("gaussian_circle")(truncation=2.5)`). How close to 1 do you get?
3. Replace `"gaussian"` by each of the other kernels in the interpolation cell. Which one
   gives the smallest error at `l = h`? Which needs the fewest pairs?
4. Eq. 16 is a sum over `j` with weights `m_j / M_j`. Show on paper that for
   `f = M` it reproduces eq. 18, and check it numerically with `interpolate(M, ...)`.
5. Set `jitter = 0` and rerun the last two cells. Then, for the jittered cloud, compute
   the moment $B_k = \sum_j \frac{m_j}{M_j}(x_j - x_k)\,\partial W_{kj}/\partial x_k$ with
   `velocity_gradient` (hint: use the velocity field $u = x$, $v = 0$) and divide the
   estimated $\partial u/\partial x$ by it. How close to $a$ do you get?
"""
    ),
]


# ---------------------------------------------------------------------------------------
# 2. Neighbour searches
# ---------------------------------------------------------------------------------------

NEIGHBOURS = [
    md(
        r"""
# 2. Neighbour searches: heapsort, linked list, tree

Every SPH sum runs over the pairs of parcels closer than the kernel's reach. Finding
those pairs is the neighbour search. Testing all $n(n-1)/2$ pairs (brute force) is
simple and slow; the paper (section 3.5) sorts the parcels by $x$ with a heap sort and
scans an $x$ window per parcel, which suits a long, narrow river. Others use a grid of
cells (linked lists) or a tree.

riverice's rule: a pair $(i, j)$ is found when $r_{ij} < \max(R_i, R_j)$, each unordered
pair once with $i < j$ -- and **every method returns the same set**.
"""
    ),
    SETUP,
    code(
        """
import time

import riverice.neighbours as neighbours

print(neighbours.available())
"""
    ),
    md(
        r"""
## A river-shaped cloud of parcels

A channel 20 times longer than wide, parcels scattered at random with variable radii
(as smoothing lengths vary in a jam).
"""
    ),
    code(
        """
rng = np.random.default_rng(7)
n = 3000
positions = np.column_stack([rng.uniform(0, 5000, n), rng.uniform(0, 250, n)])
radius = rng.uniform(20, 40, n)          # m

plt.figure(figsize=(10, 1.6))
plt.scatter(*positions.T, s=1)
plt.gca().set_aspect("equal")
plt.title(f"{n} parcels in a 5000 m x 250 m reach");
"""
    ),
    code(
        """
reference = neighbours.get("brute-force")().pairs(positions, radius).as_set()
print(f"brute force: {len(reference)} pairs")
for name in neighbours.available():
    found = neighbours.get(name)().pairs(positions, radius).as_set()
    print(f"{name:12s} same pairs as brute force: {found == reference}")
"""
    ),
    md(
        r"""
## Circle or square window

The paper searches a square window, $|\Delta x|, |\Delta y| < R$ (section 3.4, the
$4l \times 4l$ square). It holds more pairs than the circle of the same radius: by the
ratio of the areas, $4/\pi$, for a uniform cloud.
"""
    ),
    code(
        """
search = neighbours.get("heapsort")()
n_circle = len(search.pairs(positions, radius, window="circle"))
n_square = len(search.pairs(positions, radius, window="square"))
print(f"circle: {n_circle}, square: {n_square}, ratio {n_square / n_circle:.3f} "
      f"(4/pi = {4 / np.pi:.3f})")
"""
    ),
    md(
        r"""
## How the cost grows with the number of parcels

We time each method at a few sizes (a first call compiles the numba code, so we call
once before timing). Brute force grows like $n^2$; the others like $n \log n$ or $n$.
These are quick, rough timings on a shared machine; the benchmark scripts in
`benchmarks/` measure properly.
"""
    ),
    code(
        """
sizes = [250, 500, 1000, 2000, 4000]
times = {name: [] for name in neighbours.available()}
for name in times:
    search = neighbours.get(name)()
    search.pairs(positions[:100], radius[:100])          # warm-up (numba compilation)
    for m in sizes:
        side = 10.0 * m**0.5                               # keeps the density constant
        pos = np.column_stack([rng.uniform(0, 5 * side, m), rng.uniform(0, side / 5, m)])
        best = np.inf
        for _ in range(3):                                 # best of three: less noise
            start = time.perf_counter()
            search.pairs(pos, 30.0)
            best = min(best, time.perf_counter() - start)
        times[name].append(best)

for name, t in times.items():
    plt.loglog(sizes, t, "o-", label=name)
plt.xlabel("number of parcels (constant density)")
plt.ylabel("wall time of one search (s)")
plt.legend()
plt.grid(True, which="both", alpha=0.3);
"""
    ),
    md(
        r"""
## Exercises

1. Make the cloud square instead of long and narrow (same number of parcels). Which
   method gains, which loses? Explain with how each method narrows down the candidates.
2. Give one parcel a radius ten times the others'. How does each method cope (time, and
   are the pairs still the same)? Why does the rule use $\max(R_i, R_j)$ rather than
   $R_i$ alone?
3. Count, for each parcel, its neighbours with the square window at $R = 2l$ on a
   lattice of spacing $l$. Compare with the 5 x 5 parcels of eq. 45.
4. Read `riverice/neighbours/heapsort.py`. Where does the heap sort happen, and what
   is the $x$ window of each parcel?
"""
    ),
]


# ---------------------------------------------------------------------------------------
# 3. The viscous-plastic law and why a jam stops
# ---------------------------------------------------------------------------------------

LAW = [
    md(
        r"""
# 3. The viscous-plastic law, and why a jam stops

The ice stress follows Hibler's viscous-plastic law (eqs. 5--7):

$$\sigma_{ij} = 2\upsilon\dot\varepsilon_{ij}
+ (\varsigma-\upsilon)\dot\varepsilon_{kk}\delta_{ij}
- \tfrac{P}{2}\delta_{ij},\qquad
\varsigma = \frac{P}{2\Delta},\quad \upsilon = \frac{\varsigma}{e^2}.$$

When the ice deforms at all, the stress sits on an elliptical **yield curve** whatever
the rate -- the plastic behaviour that lets a jam carry the drag of the current. But at
rest $\Delta \to 0$ and the viscosities blow up, so codes cap them. The cap turns the law
viscous at small rates, and a viscous material cannot stand still under a load. The
paper's remedy is the **critical stoppage** of eq. 50. This notebook shows all three.
"""
    ),
    SETUP,
    code(
        """
from riverice.laws import StrainRates, ViscousPlasticLaw, ice_strength_eq7, principal_values

law = ViscousPlasticLaw(stoppage="off")
print(law)
"""
    ),
    md(
        r"""
## Ice strength, eq. 7

$P$ grows linearly with thickness and very steeply with concentration ($j = 15$): loose
ice has almost no strength; ice at $N_{max} = 0.6$ has it all.
"""
    ),
    code(
        """
N = np.linspace(0.3, 0.6, 100)
for t in [0.2, 0.5, 1.0, 2.0]:
    plt.semilogy(N, ice_strength_eq7(t, N), label=f"t = {t} m")
plt.xlabel("concentration N")
plt.ylabel("P (Pa)")
plt.legend()
plt.title("Eq. 7");
"""
    ),
    md(
        r"""
## Isotropic compression at yield gives $\sigma = -P$

With the corrected eqs. 22--24 (the printed ones have wrong derivatives and signs),
squeezing the ice equally in both directions gives $\sigma_{xx} = \sigma_{yy} = -P$ at
any rate fast enough to be above the cap. This is why $P$ of eq. 7 is the *isotropic
compressive strength*, and why eq. 47 follows from a jam at rest with $\sigma = -P$.
"""
    ),
    code(
        """
P = np.array([1000.0])
for rate in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7]:
    g = StrainRates(dudx=np.array([-rate]), dudy=np.zeros(1), dvdx=np.zeros(1),
                    dvdy=np.array([-rate]))
    sxx, syy, sxy = law.stress(g, P)
    print(f"rate {rate:.0e} 1/s:  sxx/P = {sxx[0] / P[0]:+.3f}")
"""
    ),
    md(
        r"""
Above the cap (`delta_min`, here {delta} 1/s) the stress is plastic, $-P$. Below it the
law is linear viscous and the stress relaxes towards $-P/2$: the pressure term alone.
A jam that comes to rest under the plain capped law is held by $-P/2$, half the
strength eq. 47 assumes.

## The yield ellipse

Take random strain-rate directions above the cap and plot the principal stresses.
They lie on Hibler's ellipse (the half with $\sigma_1 \ge \sigma_2$), from the
tensile corner at $(0, 0)$ to the isotropic-compression corner at $(-P, -P)$. Far below
the cap the stress collapses to near $(-P/2, -P/2)$.
""".replace("{delta}", "1e-4")
    ),
    code(
        """
rng = np.random.default_rng(0)
m = 2000
g = StrainRates(*(rng.normal(size=(4, m)) * 1e-2))
sxx, syy, sxy = law.stress(g, np.full(m, 1000.0))
s1, s2 = principal_values(sxx, syy, sxy)
plt.figure(figsize=(5, 5))
plt.scatter(s1 / 1000, s2 / 1000, s=2, label="strain rates above the cap")
plt.scatter([-1], [-1], c="r", label="isotropic compression")
g_slow = StrainRates(*(rng.normal(size=(4, m)) * 1e-6))
sxx, syy, sxy = law.stress(g_slow, np.full(m, 1000.0))
s1, s2 = principal_values(sxx, syy, sxy)
plt.scatter(s1 / 1000, s2 / 1000, s=2, label="strain rates far below the cap")
plt.xlabel("sigma_1 / P")
plt.ylabel("sigma_2 / P")
plt.gca().set_aspect("equal")
plt.legend(fontsize=8);
"""
    ),
    md(
        r"""
## How much shear can moving ice carry?

On any plane, a parcel on the ellipse carries at most $P/(2e)$ of shear (0.25 P for the
paper's $e = 2$), and only in pure shear. Ice beside a bank is sheared along the bank
($\partial u/\partial y = \gamma$) while the jam also shortens
($\partial u/\partial x = -c$). With eqs. 5-6 the bank-tangential shear is then

$$\frac{|\sigma_{xy}|}{P} = \frac{r}{2e\sqrt{e^2 + 1 + r^2}}, \qquad r = \gamma / c,$$

which reaches the cap only as $r \to \infty$: the more the ice converges, the more of
its strength goes into pressure and the less into shear. The cell checks the formula
against the law and plots it.
"""
    ),
    code(
        """
r = np.logspace(-1.5, 2, 300)                  # shear rate over convergence rate
c = 1e-3                                        # convergence, 1/s (above the cap)
for e in (1.5, 2.0, 2.5):
    law_e = ViscousPlasticLaw(e=e, stoppage="off")
    rates = StrainRates(dudx=np.full_like(r, -c), dudy=r * c, dvdx=np.zeros_like(r),
                        dvdy=np.zeros_like(r))
    sxx, syy, sxy = law_e.stress(rates, np.full(r.size, 1000.0))
    formula = r / (2 * e * np.sqrt(e**2 + 1 + r**2))
    assert np.allclose(np.abs(sxy) / 1000.0, formula, rtol=1e-12, atol=0.0)
    line, = plt.semilogx(r, np.abs(sxy) / 1000.0, label=f"e = {e}")
    plt.axhline(1 / (2 * e), color=line.get_color(), ls=":", lw=1)
plt.axhspan(0.14, 0.17, color="0.85", label="Fig. 4 jam (e = 2), wall row while forming")
plt.xlabel("shear rate / convergence rate, r")
plt.ylabel("|sigma_xy| / P")
plt.legend(fontsize=8);
"""
    ),
    md(
        r"""
The dotted lines are the caps. The grey band is what riverice measures on the wall row
of the Fig. 4 jam while it forms (the plain-law parcels; verification page, "Moving ice
is weaker in shear than held ice"): 0.14-0.17 P, 56-67 % of the cap, as if the shear rate
there were 1.5-2 times the convergence rate. The finished jam's bank coefficient comes
out about 1.6 times that shear, 0.22-0.27, below Pariset & Hausser's $\mu_1 = 0.29$ that
eq. 48 assumes: in this model the bank coefficient is a property of how the ice flows
while the jam forms, not only of the bank.
"""
    ),
    md(
        r"""
## What this does to a jam

For the paper's verification case (section 4) riverice's analytic module gives the jam
profile of eq. 47, which assumes a rest stress of $-P$, and the same balance with the
plain capped law's $-P/2$ (twice the slope of $t^2$).
"""
    ),
    code(
        """
from riverice import analytic

case = dict(t_io=0.2, v_water=0.6, c_w=0.02)                 # section 4 of the paper
volume = analytic.ice_volume_per_width(0.6, 0.2, 4500.0)      # m^2 of ice per m of width
for factor, label in [(1.0, "rest stress -P (eq. 47)"), (0.5, "rest stress -P/2 (capped law)")]:
    length, toe = analytic.jam_length_eq47(volume, rest_stress_factor=factor, **case)
    x = np.linspace(0, length, 200)
    plt.plot(x, analytic.jam_thickness_eq47(x, rest_stress_factor=factor, **case),
             label=f"{label}: {length:.0f} m long, {toe:.2f} m at the boom")
plt.xlabel("distance from the head of the jam, x_j (m)")
plt.ylabel("thickness (m)")
plt.legend(fontsize=8);
"""
    ),
    md(
        r"""
## The critical stoppage, eq. 50

When a parcel is slow (< 1 mm/s), slowing, and hardly shearing
($\delta = |\dot\varepsilon_1 - \dot\varepsilon_2| < 10^{-4}$ 1/s), its stress is
frozen and thereafter scaled with the strength: $\sigma_{ij} = \sigma_{ij,c} P / P_c$.
*What* is frozen is a choice riverice exposes (`stoppage=`): `"paper"` (the capped
stress of that moment, as literally specified), `"plastic"` (the stress on the yield
ellipse for the current strain-rate direction) or `"isotropic"` ($-P\,\mathbf I$).
The memory lives in the parcels, not in the law.
"""
    ),
    code(
        """
from riverice.parcels import Parcels


def slow_parcel():
    p = Parcels.from_arrays(position=np.zeros((1, 2)), mass=[1.0e5], smoothing_length=[50.0],
                            thickness=[1.0], concentration=[0.6],
                            velocity=np.array([[3e-4, 0.0]]))
    p.prev_speed[:] = 1e-3                        # it was faster a step ago
    return p


rates = StrainRates(dudx=np.array([-2e-6]), dudy=np.zeros(1), dvdx=np.zeros(1),
                    dvdy=np.array([-2e-6]))       # slow, nearly isotropic squeeze
P = np.array([1000.0])
for mode in ["off", "paper", "plastic", "isotropic"]:
    parcels = slow_parcel()
    sxx, syy, sxy = ViscousPlasticLaw(stoppage=mode).stress(rates, P, parcels)
    print(f"stoppage={mode:9s} sxx/P = {sxx[0] / P[0]:+.3f}  critical={parcels.critical[0]}  "
          f"stopped={parcels.stopped[0]}")
"""
    ),
    md(
        r"""
Only a stoppage that freezes the plastic state holds the jam at $-P$; the literal
`"paper"` mode freezes whatever the capped law gave at that moment, close to $-P/2$
for a slow parcel.

## Exercises

1. Lower the cap (`ViscousPlasticLaw(stoppage="off", delta_min=1e-9)`) and redo the
   isotropic-compression table. Below which rate does the stress leave $-P$ now? What
   does a smaller `delta_min` cost in a simulation (hint: the explicit viscous time
   step is about $l^2 M \Delta_{min} / P$)?
2. Under uniaxial compression ($\dot\varepsilon_{xx} < 0$, the rest zero) show on
   paper that $\sigma_{xx} = -(\sqrt5/4 + 1/2) P \approx -1.06 P$ for $e = 2$, and
   check it with `law.stress`.
3. Use the *printed* eq. 22 (with $\partial u/\partial y$ and the minus sign) by hand
   for isotropic compression. What $\sigma_{xx}/P$ do you get? (The errata page has the
   answer.)
4. In the stoppage cell, make the parcel shear ($\partial u/\partial y = 10^{-3}$).
   Which condition of eq. 50 fails, and what does the law return?
5. Derive the shear formula above from eqs. 5-6 ($\Delta$ of eq. 6 with
   $\dot\varepsilon_I = -c$ and $\dot\varepsilon_{II} = c\sqrt{1 + r^2}$). What $r$ would
   the wall row need for a bank-tangential shear of 0.18 P at $e = 2$? And what is the
   largest shear any plane carries at that $r$ (hint: ``principal_values``)?
"""
    ),
]


# ---------------------------------------------------------------------------------------
# 4. Boundary treatments side by side
# ---------------------------------------------------------------------------------------

BOUNDARIES = [
    md(
        r"""
# 4. Boundary treatments side by side

A kernel sum near a river bank is cut short: there is no ice beyond the bank, so the
density comes out low, the ice is not pushed back, and a parcel may drift through the
wall. Section 3.3 of the paper lists three remedies and chooses the **method of
images**: every parcel within $2l$ of the bank gets a mirror parcel behind it, with the
same mass, concentration and pressure, the tangential velocity kept and the normal one
reversed, and the shear stress reversed. The alternatives are **fixed (immobile)
particles** along the bank and a **repulsive force**. Bank friction (eq. 40) acts on
the parcels that press on the bank.

riverice has all three behind one interface (`ghosts`, `forces`, `constrain`); here
they meet the same ice field.
"""
    ),
    SETUP,
    code(
        """
import riverice.boundaries as boundaries
from riverice.boundaries.base import Ghosts
from riverice.geometry import Polyline
from riverice.kernels import get as get_kernel
from riverice.neighbours import get as get_search
from riverice.parcels import Parcels
from riverice.sph import mass_density, pair_geometry, velocity_gradient

print(boundaries.available())
"""
    ),
    md(
        """
## An ice field against a straight bank

Thirty by eight parcels of 50 m by 50 m (thickness 0.2 m, concentration 0.6, so
$M_0 = \\rho_i N t$) lie on the water with the bank along $y = 0$. The first row's
centres are $l/2 = 25$ m off the bank.
"""
    ),
    code(
        """
h, nx, ny = 50.0, 30, 8
X, Y = np.meshgrid((np.arange(nx) + 0.5) * h, (np.arange(ny) + 0.5) * h)
positions = np.column_stack([X.ravel(), Y.ravel()])
M0 = 917.0 * 0.6 * 0.2                                # kg/m^2
parcels = Parcels.from_arrays(positions, mass=M0 * h * h, smoothing_length=h,
                              thickness=0.2, concentration=0.6)
bank = Polyline(np.array([[-500.0, 0.0], [2000.0, 0.0]]))
kernel = get_kernel("gaussian")()
search = get_search("kdtree")()

treatments = {
    "none": None,
    "images": boundaries.get("images")(),
    "fixed": boundaries.get("fixed")(),
    "repulsive": boundaries.get("repulsive")(),
}


def sums_with(treatment):
    \"\"\"Density and velocity gradient of the real parcels with the treatment's ghosts.\"\"\"
    ghosts = treatment.ghosts(parcels, [bank]) if treatment else Ghosts.empty()
    pos = np.vstack([parcels.position, ghosts.position])
    l = np.concatenate([parcels.smoothing_length, ghosts.smoothing_length])
    m = np.concatenate([parcels.mass, ghosts.mass])
    pairs = search.pairs(pos, kernel.search_radius(l), window=kernel.window)
    geom = pair_geometry(pos, l, pairs, kernel, n_real=parcels.n)
    M = mass_density(m, geom)
    dens = np.concatenate([M, ghosts.density])
    rates = velocity_gradient(np.vstack([parcels.velocity, ghosts.velocity]), m, dens, geom)
    return M, rates, ghosts


# a shear flow along the bank: 0.5 m/s at the far edge, sliding 0.03 m/s at the bank
parcels.velocity[:, 0] = 0.03 + 0.5 * positions[:, 1] / (ny * h)
results = {name: sums_with(t) for name, t in treatments.items()}
for name, (_, _, ghosts) in results.items():
    print(f"{name:9s} {ghosts.n:4d} ghosts")
"""
    ),
    code(
        """
middle = (positions[:, 0] > 8 * h) & (positions[:, 0] < (nx - 8) * h)   # away from the ends
rows = (np.arange(ny) + 0.5) * h
fig, ax = plt.subplots(1, 2, figsize=(11, 4))
for name, (M, rates, _) in results.items():
    dens = [np.mean(M[middle & np.isclose(positions[:, 1], y)]) / M0 for y in rows]
    dudy = [np.mean(rates.dudy[middle & np.isclose(positions[:, 1], y)]) for y in rows]
    ax[0].plot(rows, dens, "o-", label=name)
    ax[1].plot(rows, dudy, "o-", label=name)
ax[1].axhline(0.5 / (ny * h), color="k", ls=":", label="exact du/dy")
ax[0].set_ylabel("M / M0")
ax[1].set_ylabel("du/dy (1/s)")
for a in ax:
    a.set_xlabel("distance from the bank (m)")
    a.legend(fontsize=8)
ax[0].set_title("mass density (eq. 18)")
ax[1].set_title("shear rate (eq. 26)");
"""
    ),
    md(
        """
What the two panels say:

* **Density.** Without ghosts (and with the repulsive force, which adds none) the first
  row sees only part of its kernel and its density is about 20 % low -- the same happens
  at the free edge of the ice on the right of the plot, where no treatment applies.
  Images restore it exactly on a lattice; fixed particles overshoot (here by about 5 %:
  their spacing and mass are a choice, see exercise 3).
* **Shear.** Images keep the tangential velocity, so the mirrored flow is symmetric and
  the shear rate falls towards zero at the bank: a **free-slip** wall. Fixed particles
  have zero velocity: a **no-slip** wall with a spurious shear layer. The paper's
  partial slip is the images plus the Coulomb friction of eq. 40, which acts only when
  the ice presses on the bank.

## Bank friction, eq. 40

Compress the ice isotropically ($\\sigma_{xx} = \\sigma_{yy} = -P$) and drag it along the
bank. The normal force of a contact parcel is $F_N = -\\sigma_N N t\\, l_B$ with
$l_B = \\sqrt{\\Delta A}$, and the friction $F_f = F_N \\tan\\phi_B$ opposes the sliding, but
never by more than it takes to stop it.
"""
    ),
    code(
        """
P = 1000.0                                              # Pa
parcels.sxx[:] = -P
parcels.syy[:] = -P
images = treatments["images"]
contact = positions[:, 1] < h
for drag_per_parcel in [5.0e4, 1.0e3]:                  # N, along +x
    other = np.column_stack([np.full(parcels.n, drag_per_parcel), np.zeros(parcels.n)])
    friction = images.forces(parcels, [bank], np.zeros((parcels.n, 2)), other, dt=10.0)
    k = np.flatnonzero(contact)[nx // 2]
    print(f"drag {drag_per_parcel:8.0f} N: F_N = {images.last_normal_force[k]:8.0f} N, "
          f"tan(phi_B) F_N = {1.04 * images.last_normal_force[k]:8.0f} N, "
          f"friction = {friction[k, 0]:+9.0f} N; parcels with friction: "
          f"{np.count_nonzero(friction[:, 0])}")
"""
    ),
    md(
        """
Only the first row (in contact) feels friction. With the smaller drag the friction is
capped by what it takes to stop the sliding parcel within the step: friction never
reverses the motion (the rule of eq. 39, with magnitudes compared -- see the errata).

## The repulsive force

Monaghan's wall force is a Lennard-Jones-like push that switches on inside a cut-off
distance $r_0$. Its strength is a constant, not tied to the ice pressure, which is why
the paper warns that strong ice forces can push parcels through.
"""
    ),
    code(
        """
from riverice.boundaries.repulsive import lennard_jones_acceleration

r0 = 25.0
r = np.linspace(2.0, 30.0, 200)
for strength in [1.0, 10.0]:
    plt.semilogy(r, lennard_jones_acceleration(r, np.full_like(r, r0), strength, 12, 4) + 1e-12,
                 label=f"D = {strength} m^2/s^2")
plt.axvline(r0, color="k", ls=":")
plt.ylim(1e-4, 1e3)
plt.xlabel("distance from the wall (m)")
plt.ylabel("acceleration (m/s^2)")
plt.legend();
"""
    ),
    md(
        """
## Crossing the bank

Finally push the first row 40 m towards and through the bank in one move and let each
treatment's `constrain` step act. The images come with a crossing guard that puts the
parcel back (and counts it); fixed particles and the repulsive force only count.
"""
    ),
    code(
        """
for name in ["images", "fixed", "repulsive"]:
    t = boundaries.get(name)()
    p = Parcels.from_arrays(positions, mass=M0 * h * h, smoothing_length=h,
                            thickness=0.2, concentration=0.6)     # a fresh copy each time
    old = p.position.copy()
    p.position[contact, 1] -= 40.0                      # 25 m off the bank -> 15 m beyond it
    t.constrain(p, old, [bank])
    outside = int(np.sum(p.position[:, 1] < 0))
    counted = getattr(t, "guard_actions", getattr(t, "crossings", None))
    print(f"{name:9s} parcels beyond the bank after constrain: {outside:3d}   counted: {counted}")
"""
    ),
    md(
        """
The guard is a last resort: in a simulation the images' push should keep parcels
inside, and the comparison of treatments counts how often the guard had to act.

## Exercises

1. Move the ice field so that the first row is only 5 m off the bank. What happens to
   the density of the first row with the images, and why does riverice keep an image at
   least `min_image_depth * l` behind the wall (hint: the Gaussian gradient at $r = 0$)?
2. Turn the bank into a bend (a `Polyline` with three vertices) and plot the images'
   positions. Which parcels get an image, and where?
3. Give the fixed particles twice and half the default spacing
   (`boundaries.get("fixed")(spacing=...)`). How does the density of the first row
   change?
4. In the friction cell, set the friction coefficient to 0 (`boundaries.get("images")(
   friction_coefficient=0.0)`). Which kind of wall do you get? What would make a
   no-slip wall out of the images?
"""
    ),
]


# ---------------------------------------------------------------------------------------
# 6. Hydrodynamics: a backwater curve under an ice cover
# ---------------------------------------------------------------------------------------

HYDRO = [
    md(
        r"""
# 6. Hydrodynamics: a backwater curve under an ice cover

The water under the ice is a shallow-water flow (section 2.2 of the paper, eqs. 8--15),
solved with lumped-mass finite elements and leapfrog time stepping. An ice cover does
two things to it: it displaces the submerged thickness $t' = \rho_i t / \rho$ of water,
and its rough underside adds friction, so for the same discharge the water has to stand
higher. Here we check the model against the classical **backwater curve** of
gradually-varied flow, open and under a fixed ice sheet:

$$\frac{dH'}{dx} = \frac{S_0 - S_f(H')}{1 - q^2/(g H'^3)},$$

with $S_f = n_b^2 q^2 / H'^{10/3}$ in open water and, under ice, the composite Manning
coefficient $n_c = \left((n_b^{3/2} + n_i^{3/2})/2\right)^{2/3}$ acting on the
hydraulic radius $R = H'/2$: $S_f = n_c^2 q^2/(H'^2 R^{4/3})$.
"""
    ),
    SETUP,
    code(
        """
from scipy.integrate import solve_ivp

from riverice.constants import GRAVITY, RHO_ICE, RHO_WATER
from riverice.hydro import FiniteElementShallowWater, IceCover, rectangle_mesh

L, B = 5000.0, 200.0              # channel length and width, m
S0 = 1e-3                         # bed slope
n_b, n_i = 0.03, 0.03             # Manning coefficients of bed and ice underside, s/m^(1/3)
q = 2.0                           # discharge per unit width, m^2/s
H_out = 3.0                       # depth at the downstream end, m
t_ice = 0.5                       # ice thickness, m
t_sub = RHO_ICE * t_ice / RHO_WATER
print(f"submerged ice thickness t' = {t_sub:.3f} m")
"""
    ),
    md(
        """
## The reference: integrate the backwater ODE upstream from the downstream depth
"""
    ),
    code(
        """
def backwater(x, ice):
    \"\"\"Total depth H(x) (lower layer plus t' under ice) from the GVF equation, m.\"\"\"
    offset = t_sub if ice else 0.0

    def rhs(_x, h):
        if ice:
            n_c = ((n_b**1.5 + n_i**1.5) / 2) ** (2 / 3)
            s_f = n_c**2 * q**2 / (h**2 * (h / 2) ** (4 / 3))
        else:
            s_f = n_b**2 * q**2 / h ** (10 / 3)
        return (S0 - s_f) / (1 - q**2 / (GRAVITY * h**3))

    xs = np.sort(np.unique(x))[::-1]
    sol = solve_ivp(rhs, (L, 0.0), [H_out - offset], t_eval=xs, rtol=1e-10, atol=1e-12)
    return np.interp(x, xs[::-1], sol.y[0][::-1]) + offset


x_plot = np.linspace(0, L, 300)
print(f"open-water normal depth {(n_b * q / S0**0.5) ** 0.6:.2f} m; "
      f"upstream depth {backwater(x_plot, False)[0]:.3f} m open, "
      f"{backwater(x_plot, True)[0]:.3f} m under ice")
"""
    ),
    md(
        """
## The finite-element model

A straight channel of 50 x 2 cells, inflow $Q = qB$ at $x = 0$, the stage held at the
downstream end, banks free-slip (a wide channel). It starts from a rough guess and runs
until the flow no longer changes. The ice is a fixed sheet: velocity zero, concentration
just below one (the model's cap), no seepage.
"""
    ),
    code(
        """
def run_model(ice, until=12000.0):
    mesh = rectangle_mesh(L, B, 50, 2, bed=lambda x, y: S0 * (L - x))
    x = mesh.nodes[:, 0]
    cover = (IceCover.uniform(mesh.n_nodes, concentration=0.999, thickness=t_ice) if ice
             else IceCover.open_water(mesh.n_nodes))
    guess = np.maximum((n_b * q / S0**0.5) ** 0.6 + (t_sub if ice else 0.0),
                       H_out - S0 * (L - x))
    model = FiniteElementShallowWater(
        mesh, mesh.bed + guess, initial_discharge=(q, 0.0), inflow_discharge=q * B,
        outflow_stage=H_out, manning_bed=n_b, manning_ice=n_i, seepage_coefficient=0.0,
        ice_cover=cover)
    model.run(until - 2000.0)
    before = model.depth.copy()
    model.run(until)
    change = np.abs(model.depth - before).max()
    return model, change


results = {}
for ice in [False, True]:
    model, change = run_model(ice)
    results[ice] = model
    x = model.mesh.nodes[:, 0]
    err = np.abs(model.depth - backwater(x, ice)).max()
    print(f"{'under ice' if ice else 'open water':10s}: {model.steps} steps, "
          f"change over the last 2000 s {change:.1e} m, largest |H - H_ref| = {err * 1000:.1f} mm")
"""
    ),
    code(
        """
fig, ax = plt.subplots(1, 2, figsize=(11, 4))
for ice, model in results.items():
    x = model.mesh.nodes[:, 0]
    order = np.argsort(x)
    label = "under ice" if ice else "open water"
    ax[0].plot(x[order], model.depth[order], ".", ms=4, label=f"FE model, {label}")
    ax[0].plot(x_plot, backwater(x_plot, ice), "k-", lw=1)
    ax[1].plot(x[order], model.eta[order], ".", ms=4, label=label)
ax[0].set_ylabel("total depth H (m)")
ax[0].set_title("depth: model (dots) and backwater ODE (lines)")
ax[1].plot(x_plot, S0 * (L - x_plot), "k-", lw=2, label="bed")
ax[1].set_ylabel("elevation (m)")
ax[1].set_title("water surface")
for a in ax:
    a.set_xlabel("x (m)")
    a.legend(fontsize=8)
"""
    ),
    code(
        """
rise = results[True].eta - results[False].eta
x = results[True].mesh.nodes[:, 0]
print(f"the ice cover raises the water level by {rise[x == 0].mean():.2f} m at the upstream "
      f"end and by {rise[x == L].mean():.2f} m at the downstream end (the stage held there)")
"""
    ),
    md(
        """
The ice raises the level upstream by much more than its submerged thickness: the
water has to push the same discharge past twice the wetted perimeter. This is the
mechanism behind the stage rise upstream of the Missouri River jam in section 5 of the
paper, where in addition the jam is thick and partly grounded.

## Exercises

1. Table I gives $n_i = 0.02$ to $0.06$. Rerun with both ends of the range. How much
   does the upstream level change? Which matters more here: the ice roughness or the
   ice thickness?
2. Refine the mesh (100 and 200 cells along). Does the largest difference from the ODE
   shrink, and at what rate?
3. Raise the downstream depth until the flow is nearly level (a lake). What does the
   ice do then, and why?
4. Let water seep through the ice (build the model with `seepage_coefficient=1.6`, eq. 9's
   lambda in m/s, instead of the 0.0 above) and give the cover a concentration of 0.6
   instead of a solid sheet. Which terms of eqs. 8--11 now carry
   water, and how does the upstream level change?
"""
    ),
]


# ---------------------------------------------------------------------------------------
# 5. The static jam against theory, with and without bank friction
# ---------------------------------------------------------------------------------------

JAM_THEORY = [
    md(
        r"""
# 5. The static jam against theory, with and without bank friction

Section 4 of the paper verifies the model on an idealised jam: a straight channel
5000 m long and 500 m wide, a uniform current of 0.6 m/s, no wind, no surface slope, and
a boom 500 m from the downstream end that holds all the ice. 900 parcels of 50 m by
50 m (0.2 m thick, concentration 0.6) drift onto the boom and jam. At rest, the jam's
internal resistance balances the water drag. Two analytic answers exist:

* **without bank friction**, eq. 47 (derived from the corrected eq. 46, see the errata):
  $t_i^2 = t_{io}^2 + \dfrac{2\rho C_w V^2}{K_p(1-\rho_i/\rho)\rho_i g}\,x_j$, with
  $K_p = \tan^2(\pi/4+\phi/2)$ and $x_j$ measured from the head of the jam;
* **with bank friction**, eqs. 48--49 (Pariset & Hausser):
  $t_i = t_{eq}\left(1 - e^{-2\mu_1 x_j/B}\right)^{1/2}$, which levels off at the
  equilibrium thickness $t_{eq}$ where the banks carry the drag.

This notebook works out both for the paper's case with `riverice.analytic`, including
the ice-volume bookkeeping that fixes how long the jam is. Then it simulates a small jam
with riverice's `Simulation`, once without and once with bank friction, and measures
each against both theories.
"""
    ),
    SETUP,
    code(
        """
from riverice import analytic

case = dict(v_water=0.6, c_w=0.02)               # current (m/s) and drag coefficient
t_io, N, width, boom_x = 0.2, 0.6, 500.0, 4500.0
volume = analytic.ice_volume_per_width(N, t_io, boom_x)   # N t L, m^2 per metre of width
print(f"ice per unit width: {volume:.0f} m^2")
"""
    ),
    md(
        """
## How long is the jam? Volume bookkeeping

Parcels keep their mass, so the integral of $N t$ along the channel is the same before
the ice drifts (0.6 x 0.2 m x 4500 m) and in the jam, where $N = N_{max} = 0.6$. Solving
$N_{max}\\int_0^L t(x_j)\\,dx_j = 540$ m$^2$ for $L$:
"""
    ),
    code(
        """
L47, toe47 = analytic.jam_length_eq47(volume, t_io=t_io, **case)
L48, toe48 = analytic.jam_length_eq48(volume, width=width, **case)
t_eq = analytic.equilibrium_thickness_eq49(width=width, **case)
mu1, mu2 = analytic.pariset_hausser_coefficients(46.0, N)
print(f"eq. 47 (no bank friction): jam {L47:.0f} m long, {toe47:.2f} m thick at the boom")
print(f"eqs. 48-49 (bank friction): jam {L48:.0f} m long, {toe48:.2f} m at the boom, "
      f"t_eq = {t_eq:.2f} m (mu_1 = {mu1:.3f}, mu_2 = {mu2:.3f})")
"""
    ),
    code(
        """
x = np.linspace(3000.0, 4600.0, 1601)
fig, ax = plt.subplots(figsize=(9, 4))
for theory, kw, label in [("eq47", dict(t_io=t_io), "eq. 47, no bank friction"),
                          ("eq48", dict(width=width), "eqs. 48-49, bank friction")]:
    prof = analytic.static_jam_profile(x, boom_x=boom_x, ice_per_width=volume, theory=theory,
                                       **kw, **case)
    ax.plot(prof.x, prof.thickness, label=f"{label}: L = {prof.length:.0f} m")
ax.axvline(boom_x, color="k", lw=3, label="boom")
ax.set_xlabel("x along the channel (m), current to the right")
ax.set_ylabel("thickness (m)")
ax.legend(fontsize=8);
"""
    ),
    md(
        """
With bank friction the thickness rises steeply near the head -- eqs. 48--49 treat the
ice as a continuum, so the head starts from zero rather than from $t_{io}$ -- and then
flattens towards $t_{eq} = 1.65$ m, because the banks carry a growing share of the drag.
This jam (920 m) is not long enough to reach $t_{eq}$: it ends at 1.33 m at the boom.
It is longer than the eq. 47 jam because the same ice is spread thinner near the boom.

## The rest stress matters: $-P$ or $-P/2$

Eq. 47 assumes the jam at rest carries $\\sigma_{xx} = -P$, the isotropic compressive
strength (the yield point of the corrected eqs. 22--24). A viscous-plastic law with a
viscosity cap relaxes to $-P/2$ at rest (tutorial 3), which doubles the slope of $t^2$:
"""
    ),
    code(
        """
for factor in [1.0, 0.5]:
    L, toe = analytic.jam_length_eq47(volume, t_io=t_io, rest_stress_factor=factor, **case)
    print(f"rest stress {-factor:+.1f} P: jam {L:.0f} m long, {toe:.2f} m at the boom")
"""
    ),
    md(
        r"""
About 20 % shorter and thicker. A simulation that is meant to reproduce eq. 47 has to
keep the plastic stress when the ice stops -- that is what the critical stoppage of
eq. 50 is for, and why riverice lets you choose what it freezes (`stoppage=`).

## A small jam, simulated

The paper's jam (900 parcels, hours of simulated time) takes minutes to compute. The
same physics fits a tutorial on a smaller channel: 800 m long and 100 m wide, a boom at
$x = 700$ m, and 96 parcels of 25 m filling $x = 100$--$700$ m (0.2 m thick, $N = 0.6$),
in the same current of 0.6 m/s. Both runs use:

* the viscous-plastic law with $\Delta_{min} = 10^{-7}$ 1/s and a critical stoppage
  (eq. 50) that freezes a plastic state when a parcel stops;
* the implicit velocity step (`leapfrog-implicit`) at the paper's Courant number 1.0;
* the method of images at the banks and the boom, images at least $l/2$ behind a wall.

Without bank friction the methods are those of the verification case
`fig3_static_jam`: the stoppage freezes the isotropic state $-P\,\mathbf I$ (so the jam
rests at $-P$, as eq. 47 assumes), zig-zag damping $\tau = 20$ s, and the Gaussian kernel
in a $6l \times 6l$ window (with the paper's $4l \times 4l$ window the force jumps where a
neighbour crosses the window's edge and parcels near the boom keep rattling at cm/s:
pitfall 7 in the theory pages).

With bank friction ($\tan\phi_B = 1.04$ in eq. 40) they are those of
`fig4_bank_friction`: Coulomb stick-slip at the banks (`stick_slip=True`: static
friction up to $F_N \tan\phi_B$ can hold ice at rest), a stoppage that freezes
$-P$ along the drag and $-K P$ across it (`stoppage="pariset-hausser"`,
$K = 1 - \sin\phi$) with a viscous shear resistance, so that the creeping ice carries
the shear that takes the drag to the banks; here with zig-zag damping $\tau = 60$ s and
the paper's window, which keep this small run quick (the verification case itself uses
the Fig. 3 case's $\tau = 20$ s, $6l \times 6l$ window and Courant number 0.3).
"""
    ),
    code(
        """
import time

from riverice.boundaries.images import ImageBoundary
from riverice.forces import ExternalForces
from riverice.geometry.channel import Channel
from riverice.hydro.prescribed import UniformCurrent
from riverice.integrators import INTEGRATORS
from riverice.kernels.gaussian import Gaussian
from riverice.laws import ViscousPlasticLaw
from riverice.simulation import Simulation, lattice_parcels

small = dict(length=800.0, width=100.0, boom_x=700.0, fill_from=100.0, size=25.0)
V, c_w = case["v_water"], case["c_w"]


def jam_simulation(bank_friction):
    \"\"\"The small jam, ready to run; bank_friction is tan(phi_B) of eq. 40.\"\"\"
    channel = Channel.straight(small["length"], small["width"], booms_at=(small["boom_x"],))
    parcels = lattice_parcels(small["fill_from"], small["boom_x"], 0.0, small["width"],
                              small["size"], t_io, N)
    if bank_friction == 0.0:  # the fig3_static_jam methods
        law = ViscousPlasticLaw(delta_min=1e-7, stoppage="isotropic", release="never")
        boundary = ImageBoundary(friction_coefficient=0.0, min_image_depth=0.5)
        kernel, damping = Gaussian(truncation=3.0), 20.0
    else:  # the fig4_bank_friction methods
        law = ViscousPlasticLaw(delta_min=1e-7, stoppage="pariset-hausser", release="never")
        boundary = ImageBoundary(friction_coefficient=bank_friction, min_image_depth=0.5,
                                 stick_slip=True)
        kernel, damping = Gaussian(), 60.0
    return Simulation(
        parcels, channel, law=law, kernel=kernel, boundary=boundary,
        integrator=INTEGRATORS.create("leapfrog-implicit", courant=1.0),
        hydrodynamics=UniformCurrent((V, 0.0)),
        forces=ExternalForces(water_drag_coefficient=c_w),
        damping_time=damping,
    )


class SpeedRecord:
    \"\"\"Observer: time, largest and median parcel speed after every step (s, m/s).\"\"\"

    def __init__(self):
        self.rows = []

    def __call__(self, sim):
        speed = np.hypot(*sim.parcels.velocity.T)
        self.rows.append((sim.time, speed.max(), np.median(speed)))


runs = {}
for label, friction in [("no bank friction", 0.0), ("bank friction 1.04", 1.04)]:
    sim, record = jam_simulation(friction), SpeedRecord()
    start = time.perf_counter()
    sim.run(2500.0, observers=[record])
    runs[label] = dict(sim=sim, speeds=np.array(record.rows))
    print(f"{label}: {sim.parcels.n} parcels, {sim.step_count} steps to t = {sim.time:.0f} s, "
          f"{time.perf_counter() - start:.1f} s of wall time")
"""
    ),
    md(
        r"""
## Measuring a simulated jam

Parcels keep their mass; their thickness comes from the SPH density (eq. 18, and
$t = M/(\rho_i N_{max})$ once $N$ reaches $N_{max}$). To compare with theory we need
the head of the jam: here the mean $x$ of the upstream-most row of parcels minus half
the distance to the second row (a row = as many parcels as fit across, 4). Then each
parcel has its $x_j$, and the relative $L_2$ error of the thickness is taken over the
jam body, one parcel size away from the head and from the boom (where an SPH sum sees
an edge). The ice volume per width is $0.6 \times 0.2 \times 600 = 72$ m$^2$.
"""
    ),
    code(
        """
small_volume = analytic.ice_volume_per_width(N, t_io, small["boom_x"] - small["fill_from"])
width_small = small["width"]
theories = {
    "eq. 47": dict(
        thickness=lambda xj: analytic.jam_thickness_eq47(xj, t_io=t_io, **case),
        length=analytic.jam_length_eq47(small_volume, t_io=t_io, **case)[0]),
    "eqs. 48-49": dict(
        thickness=lambda xj: analytic.jam_thickness_eq48(xj, width=width_small, **case),
        length=analytic.jam_length_eq48(small_volume, width=width_small, **case)[0]),
}


def measure(sim):
    \"\"\"Head, length, x_j of every parcel and the L2 error against each theory.\"\"\"
    p = sim.parcels
    across = round(width_small / small["size"])
    x_sorted = np.sort(p.position[:, 0])
    row1, row2 = x_sorted[:across].mean(), x_sorted[across:2 * across].mean()
    head = row1 - 0.5 * (row2 - row1)
    length = small["boom_x"] - head
    xj = p.position[:, 0] - head
    body = (xj >= small["size"]) & (xj <= length - small["size"])
    out = dict(head=head, length=length, xj=xj, thickness=p.thickness.copy())
    for name, th in theories.items():
        t_th = th["thickness"](np.clip(xj[body], 0, None))
        out[name] = np.sqrt(np.sum((p.thickness[body] - t_th) ** 2) / np.sum(t_th**2))
    return out


print(f"theory: eq. 47 jam {theories['eq. 47']['length']:.0f} m, "
      f"eqs. 48-49 jam {theories['eqs. 48-49']['length']:.0f} m long "
      f"(t_eq = {analytic.equilibrium_thickness_eq49(width=width_small, **case):.2f} m "
      f"for B = {width_small:.0f} m)\\n")
rest_speed = 5e-4  # m/s, the rest criterion of the verification cases
for label, run in runs.items():
    m = run["measured"] = measure(run["sim"])
    t_end, v_max, v_median = run["speeds"][-1]
    print(f"{label}:")
    dl = {name: 100 * (m["length"] / th["length"] - 1) for name, th in theories.items()}
    print(f"  jam length {m['length']:.0f} m  (eq. 47: {dl['eq. 47']:+.1f} %, "
          f"eqs. 48-49: {dl['eqs. 48-49']:+.1f} %)")
    print(f"  L2 error of the thickness: {100 * m['eq. 47']:.1f} % against eq. 47, "
          f"{100 * m['eqs. 48-49']:.1f} % against eqs. 48-49")
    print(f"  at t = {t_end:.0f} s: largest speed {1000 * v_max:.1f} mm/s, median "
          f"{1000 * v_median:.1f} mm/s; at rest (all below 0.5 mm/s): {v_max < rest_speed}")
"""
    ),
    code(
        """
fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), sharey=True)
xs = np.linspace(0.0, max(th["length"] for th in theories.values()) * 1.05, 300)
for ax, (label, run) in zip(axes, runs.items(), strict=True):
    m = run["measured"]
    ax.plot(m["xj"], m["thickness"], "o", ms=3, alpha=0.5, label="parcels")
    bins = np.arange(0.0, m["length"] + small["size"], small["size"] / 2)
    k = np.digitize(m["xj"], bins)
    means = [(m["xj"][k == b].mean(), m["thickness"][k == b].mean()) for b in np.unique(k)]
    ax.plot(*np.array(means).T, "-", color="C0", lw=2, label="width average")
    for (name, th), style in zip(theories.items(), ["k-", "k--"], strict=True):
        inside = xs <= th["length"]
        ax.plot(xs[inside], th["thickness"](xs[inside]), style,
                label=f"{name} (L2 {100 * m[name]:.1f} %)")
    ax.axvline(m["length"], color="C3", lw=3, alpha=0.5, label="boom")
    ax.set(title=label, xlabel="distance from the jam head x_j (m)")
    ax.legend(fontsize=8)
axes[0].set_ylabel("thickness (m)");
"""
    ),
    code(
        """
for label, run in runs.items():
    t, v_max, v_median = run["speeds"].T
    line, = plt.semilogy(t, v_max, label=f"{label}: largest")
    plt.semilogy(t, v_median, "--", color=line.get_color(), label=f"{label}: median")
plt.axhline(rest_speed, color="k", lw=0.8)
plt.text(50, rest_speed * 1.2, "rest criterion 0.5 mm/s", fontsize=8)
plt.xlabel("time (s)")
plt.ylabel("parcel speed (m/s)")
plt.legend(fontsize=8);
"""
    ),
    md(
        r"""
How to read this (the numbers above come from this run of the code, whatever they are):

* **Without bank friction** the simulated profile should lie on eq. 47, the theory the
  stoppage was chosen for. The issue's target for the paper-size case is an $L_2$ error
  within 5 % and a length within 5 %; a 96-parcel jam with four parcels across is coarse,
  so expect a few per cent more.
* **With bank friction** eqs. 48--49 predict a longer, thinner jam, levelling off
  towards $t_{eq}$. Whether riverice's jam follows them is an open question of the
  project; the cell below says which theory this run is closer to. The paper-size case
  `fig4_bank_friction` asks the same question (its status in the report further down is
  read from the last verification run). Two things are needed for the jam to follow
  eqs. 48--49, both measured in that case: the friction of eq. 40 acts only on the
  parcels touching a bank and reaches the rest of the width only through the shear
  stress $\sigma_{xy}$ of the ice, so the frozen state must carry shear (a stoppage that
  freezes $-P\,\mathbf I$ carries none: the interior slides past the bank rows and the
  jam follows eq. 47, exercise 7); and friction that acts only on moving ice lets a
  jam at rest creep until the boom takes the whole load, so the banks need static
  (stick-slip) friction. The shear of this rest state is viscous: once the parcels
  stop, the stoppage, not the banks, holds the interior (the case measures the force
  residual), and the profile is the one the jam had when it stopped.
* **Is the jam at rest?** Theory describes a jam at rest; the speed plot shows how far
  this one is from the 0.5 mm/s criterion after 2500 s. A comparison made while parcels
  still creep measures a jam that is still changing (exercise 4).
"""
    ),
    code(
        """
m = runs["bank friction 1.04"]["measured"]
closer = min(theories, key=lambda name: m[name])
print(f"bank-friction run: L2 {100 * m['eqs. 48-49']:.1f} % against eqs. 48-49, "
      f"{100 * m['eq. 47']:.1f} % against eq. 47 -> closer to {closer}")
print(f"within the 5 % L2 target of eqs. 48-49: {m['eqs. 48-49'] <= 0.05}")
m0 = runs["no bank friction"]["measured"]
print(f"no-friction run within the 5 % L2 target of eq. 47: {m0['eq. 47'] <= 0.05}")
"""
    ),
    md(
        r"""
## The paper-size cases

The verification runner simulates the paper's jam: `riverice verify` runs the cases
`fig3_static_jam` (no bank friction, against eq. 47) and `fig4_bank_friction` (against
eqs. 48--49), and the documentation carries the report of its last run. The next cell
reads that report -- it shows whatever the last run measured, pass or fail, and says so
when a case is not in it.
"""
    ),
    code(
        """
import json
from pathlib import Path

from IPython.display import Image, display

import riverice

report_dir = Path(riverice.__file__).resolve().parents[1] / "docs" / "verification_report"
report_file = report_dir / "report.json"
report = json.loads(report_file.read_text()) if report_file.exists() else {"cases": []}
print(f"report of {report.get('created_utc', '-')}, quick mode: {report.get('quick')}")


def number(x):
    return f"{x:.4g}" if isinstance(x, float) else str(x)


for name in ["fig3_static_jam", "fig4_bank_friction"]:
    entry = next((c for c in report["cases"] if c["name"] == name), None)
    if entry is None:
        print(f"\\n{name}: not in this report (run `riverice verify {name}`)")
        continue
    print(f"\\n{name}: {entry['status'].upper()}")
    for m in entry["metrics"]:
        verdict = "pass" if m["passed"] else "FAIL"
        print(f"  {m['name']}: {number(m['value'])} ({m['comparison']} "
              f"{number(m['tolerance'])} {m['unit']}) {verdict}")
    if entry.get("error"):
        print("  error:", entry["error"].strip().splitlines()[-1])
    for figure in entry["figures"]:
        display(Image(filename=str(report_dir / figure), width=600))
"""
    ),
    md(
        r"""
## Sensitivity

The drag grows with the square of the current, so faster water makes a much thicker,
shorter jam for the same ice:
"""
    ),
    code(
        """
speeds = np.linspace(0.3, 1.2, 10)
for name, fn in [("eq. 47", lambda v: analytic.jam_length_eq47(volume, t_io=t_io, v_water=v,
                                                               c_w=0.02)),
                 ("eq. 48", lambda v: analytic.jam_length_eq48(volume, width=width, v_water=v,
                                                               c_w=0.02))]:
    lengths, toes = np.array([fn(v) for v in speeds]).T
    plt.plot(speeds, toes, "o-", label=f"{name}: thickness at the boom")
plt.xlabel("current V (m/s)")
plt.ylabel("thickness at the boom (m)")
plt.legend();
"""
    ),
    md(
        """
## Exercises

1. Show from eq. 46 that the toe thickness of eq. 47 grows like $V$ for a long jam
   ($t^2 \\gg t_{io}^2$), and check it in the last figure.
2. For the bank-friction jam, at what distance from the head does the thickness reach
   95 % of $t_{eq}$? How does that distance scale with the width $B$?
3. Double the ice supply (a 9000 m long field). How much longer does each jam get?
   Why is the answer so different for eqs. 47 and 48?
4. Run the small jams for 6000 s instead of 2500 s (`sim.run(6000.0, ...)`). Does the
   largest speed fall below the rest criterion? How do the $L_2$ errors change -- was
   the comparison at 2500 s a comparison with a jam at rest?
5. In `jam_simulation`, switch the critical stoppage off (`stoppage="off"`: the plain
   capped law) and compare the no-friction jam with the $-P/2$ line of the rest-stress
   section. (The gallery page on the constitutive laws runs this same jam with four
   laws.)
6. Widen the channel to 200 m (`small["width"] = 200.0`, eight parcels across) and
   rerun with bank friction. How do $t_{eq}$ and the eqs. 48--49 jam change, and does
   the simulated jam follow them?
7. In the bank-friction branch of `jam_simulation`, freeze $-P\\,\\mathbf I$ instead
   (`stoppage="isotropic"`), then separately turn the static friction off
   (`stick_slip=False`). Which theory does each jam follow now, and why?
8. Run a paper-size case yourself, `riverice verify --quick fig3_static_jam` (a few
   minutes), and compare its profile with the lines of the first figure. Where does
   the simulated jam depart from theory?
"""
    ),
]


# ---------------------------------------------------------------------------------------
# 7. The boom study
# ---------------------------------------------------------------------------------------

BOOM = [
    md(
        r"""
# 7. The boom study: ice, water and the load on a boom

Section 5 of the paper asks an engineering question: can a floating ice boom on the
lower Missouri River hold the ice run, and what load does it take? Answering it needs
everything at once: the SPH ice, the finite-element (FE) shallow-water model under it
(tutorial 6), their coupling, and the processes the paper's conclusion names --
**entrainment** of floes that turn under at the boom, **erosion** of the jam's
underside, and the boom's **limiting load**, above which it submerges and lets the
ice pass.

riverice's full study (`verification/boom_study.py` on the reconstructed reach of
`verification/missouri_reach.py`, the built-in scenario `missouri`, sweeps with
`riverice sweep`) runs for hours; its results are on the *Ice-boom feasibility study*
page of these docs. This notebook runs a very small version of the same coupled
problem in well under a minute: a straight channel, a boom across it, half an hour of an ice
run. It plots the boom load over time and across the channel, compares it with static
jam theory, and switches processes on.
"""
    ),
    SETUP,
    md(
        r"""
## The water: a straight channel on the FE model

1500 m long, 150 m wide, 3 m deep, a mean current of 0.6 m/s (discharge
270 m$^3$/s). The bed slope is chosen so that this is the normal depth (Manning
$n_b = 0.025$), and the stage is held at the downstream end. Under ice the model adds
the ice's roughness ($n_i = 0.02$) and its submerged thickness (eqs. 8--11).
"""
    ),
    code(
        """
import time

from riverice.hydro import FiniteElementShallowWater, rectangle_mesh

L, B, boom_x = 1500.0, 150.0, 1300.0      # channel length and width, boom position, m
H, U, n_b = 3.0, 0.6, 0.025                 # depth (m), current (m/s), bed Manning
q = H * U                                   # discharge per unit width, m^2/s
S0 = n_b**2 * q**2 / H ** (10 / 3)           # bed slope of uniform flow at depth H


def water_model():
    \"\"\"The FE shallow-water model of the channel, started at uniform flow.\"\"\"
    mesh = rectangle_mesh(L, B, 30, 3, bed=lambda x, y: S0 * (L - x))   # 50 m cells
    return FiniteElementShallowWater(
        mesh, mesh.bed + H, initial_discharge=(q, 0.0), inflow_discharge=q * B,
        outflow_stage=H, manning_bed=n_b, manning_ice=0.02)


water = water_model()
print(f"{water.mesh.n_nodes} nodes, bed slope {S0:.2e}, discharge {q * B:.0f} m^3/s")
"""
    ),
    md(
        r"""
## The ice and the boom

A field of 25 m parcels (0.2 m thick, $N = 0.6$) already drifting between $x = 500$ m
and the boom, and an ice supply of 2 m$^3$/s at the upstream end. The ice side is set up
as in the static-jam tutorial: the viscous-plastic law with the critical stoppage, the
implicit velocity step, images at the banks with bank friction $\tan\phi_B = 1.04$
(eq. 40). The boom records the force of the ice on it in 6 bins across the channel (N/m).
The water is advanced every 60 s of ice time under the ice cover of that moment
(`coupling_interval`).

`processes` are observers called after every step; each can be switched on or off.
"""
    ),
    code(
        """
from riverice.boundaries.images import ImageBoundary
from riverice.forces import ExternalForces
from riverice.geometry.channel import Channel
from riverice.inflow import IceInflow
from riverice.laws import ViscousPlasticLaw
from riverice.simulation import Simulation, lattice_parcels

t_io, N, size = 0.2, 0.6, 25.0


def boom_problem():
    \"\"\"Ice, water and boom, coupled and ready to run.\"\"\"
    channel = Channel.straight(L, B, booms_at=(boom_x,), boom_bins=6)
    parcels = lattice_parcels(500.0, boom_x, 0.0, B, size, t_io, N, velocity=(U, 0.0))
    return Simulation(
        parcels, channel,
        law=ViscousPlasticLaw(delta_min=1e-7, stoppage="isotropic", release="never"),
        integrator="leapfrog-implicit",
        boundary=ImageBoundary(friction_coefficient=1.04),
        hydrodynamics=water_model(),
        forces=ExternalForces(water_drag_coefficient=0.02),
        inflow=IceInflow(2.0, N, t_io, size),
        damping_time=20.0,
        coupling_interval=60.0,
    )


def run(processes=(), until=1800.0):
    sim = boom_problem()
    eta_before = sim.hydrodynamics.eta
    start = time.perf_counter()
    sim.run(until, observers=list(processes))
    print(f"t = {sim.time:.0f} s in {sim.step_count} ice steps and "
          f"{sim.hydrodynamics.steps} water steps, {time.perf_counter() - start:.1f} s of "
          f"wall time; {sim.parcels.n} parcels, mass balance error "
          f"{sim.mass_balance_error(initial_mass):.1e}")
    return sim, eta_before


initial_mass = boom_problem().total_mass()
base, eta_open = run()
"""
    ),
    md(
        r"""
## The boom load over time and across the channel

`boom.load_series()` gives the time of every step and the load in each bin. The mean
across the channel is the total force per unit width of the boom.
"""
    ),
    code(
        """
def boom_of(sim, processes=()):
    \"\"\"The simulation's boom, also when a BoomLimit has taken it out of the channel.\"\"\"
    booms = sim.channel.booms or [b for p in processes for b in getattr(p, "removed_booms", [])]
    return booms[0]


times, loads = boom_of(base).load_series()
edges = boom_of(base).bin_edges
centres = 0.5 * (edges[1:] + edges[:-1])

fig, ax = plt.subplots(1, 2, figsize=(12, 4))
ax[0].plot(times / 60, loads.mean(axis=1) / 1000, label="mean across the boom")
ax[0].plot(times / 60, loads.max(axis=1) / 1000, lw=0.8, label="most loaded bin")
ax[0].set(xlabel="time (min)", ylabel="boom load (kN/m)", title="Boom load over time")
ax[0].legend()
for minutes in [10, 20, 30]:
    k = min(np.searchsorted(times, 60.0 * minutes), len(times) - 1)
    window = slice(max(0, k - 10), k + 1)           # average the last 10 steps: less noise
    ax[1].plot(centres, loads[window].mean(axis=0) / 1000, "o-", label=f"t = {minutes} min")
ax[1].set(xlabel="position along the boom (m from the right bank)", ylabel="load (kN/m)",
          title="Load distribution across the channel")
ax[1].legend();
"""
    ),
    code(
        """
p = base.parcels
fig, ax = plt.subplots(figsize=(12, 2.6))
sc = ax.scatter(*p.position.T, c=p.thickness, s=12, cmap="viridis")
ax.axvline(boom_x, color="k", lw=2)
ax.set(xlim=(0, L), ylim=(0, B), xlabel="x (m)", ylabel="y (m)",
       title=f"ice thickness at t = {base.time / 60:.0f} min")
ax.set_aspect("equal")
fig.colorbar(sc, ax=ax, label="m");
"""
    ),
    md(
        r"""
## Static jam theory for the load

A jam at rest against a boom pushes on it with the depth-integrated stress at its
toe. With the internal resistance of eq. 46, $R_x = \partial(P N_{max} t)/\partial x$,
and the strength of eq. 7 at $N = N_{max}$, $P = \tfrac12 K_p (1-s)\rho_i g\,t$, that
force per unit width is

$$F = P N_{max} t = \tfrac12 K_p\,\gamma_e\,N_{max}\,t^2,\qquad
\gamma_e = (1 - s)\rho_i g,\quad s = \rho_i/\rho,\quad
K_p = \tan^2(\pi/4 + \phi/2),$$

classical static jam theory's $\tfrac12 K \gamma_e t^2$ at the toe (Pariset, Hausser &
Gagnon 1966), with the jam's porosity carried by $N_{max}$ as in eq. 46. Bank friction
enters through the toe thickness $t$ (eqs. 48--49 limit how thick the jam gets).
`riverice.processes.static_boom_load` computes it. The simulated jam is young and still
moving, and theory knows nothing of the momentum of arriving ice: compare, do not expect
equality.
"""
    ),
    code(
        """
from riverice.processes import static_boom_load

near = (p.position[:, 0] > boom_x - 2 * size) & (p.position[:, 0] < boom_x)
toe = p.thickness[near].mean()
simulated = loads[-10:].mean()                    # mean across the boom, last 10 steps
static = static_boom_load(toe)
print(f"toe thickness (parcels within {2 * size:.0f} m of the boom): {toe:.2f} m")
print(f"static jam theory 1/2 K_p gamma_e N_max t^2 = {static / 1000:.2f} kN/m")
print(f"simulated mean load on the boom             = {simulated / 1000:.2f} kN/m")
print(f"ratio simulated / static = {simulated / static:.2f}")
"""
    ),
    md(
        r"""
## The water feels the ice

The ice cover adds roughness and blocks part of the depth, so the water upstream of the
jam rises. The FE model's surface, averaged across the channel, after the run minus before:
"""
    ),
    code(
        """
x_nodes = base.hydrodynamics.mesh.nodes[:, 0]
stations = np.unique(x_nodes)
change = base.hydrodynamics.eta - eta_open
rise = [change[x_nodes == x].mean() for x in stations]     # averaged across the channel
plt.plot(stations, 100 * np.array(rise), "o-")
plt.axvline(boom_x, color="k", lw=2)
plt.xlabel("x (m)")
plt.ylabel("water level rise (cm)")
plt.title(f"water surface at t = {base.time / 60:.0f} min minus the ice-free surface");
"""
    ),
    md(
        r"""
## Switching a process on: entrainment at the boom

A floe arriving at an obstacle turns under when the approach velocity exceeds Ashton's
(1974) critical velocity $V_c = F_c\sqrt{g t (1-s)}$ with
$F_c = 2(1 - t/H)/\sqrt{5 - 3(1 - t/H)^2}$. For our 0.2 m floes in 3 m of water:
"""
    ),
    code(
        """
from riverice.processes import BoomLimit, Entrainment, critical_entrainment_velocity

print(f"V_c = {critical_entrainment_velocity(t_io, H):.2f} m/s against a current of {U} m/s")
entrainment = Entrainment()
with_entrainment, _ = run([entrainment], until=1200.0)
for event in entrainment.events[:3]:
    print(event)
print(f"... {len(entrainment.events)} entrainment events, "
      f"{entrainment.removed_volume(base.rho_ice):.0f} m^3 of ice passed under the boom")
"""
    ),
    md(
        r"""
The current is faster than $V_c$, so the floes that reach the boom turn under (the
events above) and no load builds up (the comparison plot below). The same reason makes
the full study find retention unfeasible on the reconstructed Missouri reach (see the
boom-study page).

## The boom's limiting load

A boom designed to submerge above a design load lets the ice pass once the jam pushes
too hard. With an (unrealistically small) design load of 0.5 kN/m:
"""
    ),
    code(
        """
limit = BoomLimit(design_load=500.0)              # N/m, in any bin
with_limit, _ = run([limit], until=1200.0)
print(limit.events)

fig, ax = plt.subplots()
for label, sim, procs in [("all processes off (the paper's base run)", base, ()),
                          ("entrainment on", with_entrainment, ()),
                          ("boom limit 0.5 kN/m", with_limit, (limit,))]:
    t, f = boom_of(sim, procs).load_series()
    ax.plot(t / 60, f.mean(axis=1) / 1000, label=label)
ax.set(xlabel="time (min)", ylabel="mean boom load (kN/m)")
ax.legend();
"""
    ),
    md(
        r"""
After the boom submerges it takes no load; the ice drifts over it and leaves the
channel at the outflow (counted in `sim.state.mass_out`, so the mass balance still
closes). The third process, `UnderIceErosion`, thins the thickened ice where the
under-ice current exceeds a critical velocity (1.2 m/s by default, never reached in
this slow channel).

## The real study, and parameter sweeps

`PYTHONPATH=. python verification/boom_study.py base --hours 2 --out OUT` runs the
paper's base run on the reconstructed reach (bend, bar, parabolic section, 11 km):
seconds (the 14-hour run of the Boom-study page, about two minutes; 2026-12-24). The
feasibility question is a **sweep** over discharges, run on Dask
by `riverice sweep` or its Python API `riverice.sweep`. Each member gets its folder and
a completion marker (a rerun skips finished members), and the sweep writes a summary
table. With the `static-jam` member -- the one-dimensional jam of eqs. 48--49 on the
scenario's mean width and depth, the kind of conventional model the paper says judged
retention "marginally possible" -- a sweep takes seconds (here on a local cluster of
threads):
"""
    ),
    code(
        """
import csv
import tempfile

from riverice.sweep import StaticJamMember, parse_vary, run_sweep, sweep_members

members = sweep_members([parse_vary("hydraulics.discharge=400,566,850")])
sweep = run_sweep(members, StaticJamMember("missouri"), tempfile.mkdtemp(), processes=False)
print(f"{'discharge':>10} {'toe thickness':>14} {'boom load':>10} {'jam length':>11}")
with open(sweep.summary_csv) as table:
    for row in csv.DictReader(table):
        print(f"{row['hydraulics.discharge']:>6} m3/s {float(row['max_thickness']):>12.2f} m "
              f"{float(row['max_boom_load']) / 1000:>6.1f} kN/m {float(row['jam_length']):>9.0f} m")
"""
    ),
    md(
        r"""
On the command line: `riverice sweep missouri --member static-jam --threads --vary
flow.discharge=400,566,850 --out sweep-static`; drop `--member static-jam` for full
simulations of every member (hours), and give `--scheduler ADDRESS` to use a real
Dask cluster.

## Exercises

1. Run the base case for 60 minutes instead of 30 (`run(until=3600.0)`). Does the
   mean load keep growing? How does the ratio to static jam theory change as the jam
   grows and slows down?
2. Switch the bank friction off (`ImageBoundary(friction_coefficient=0.0)` in
   `boom_problem`). Where across the channel does the load change most, and why? What
   does the total load become compared with the water drag on the whole jam per unit
   width, $N_{max}\rho C_w U^2$ times its length (eqs. 31 and 46)?
3. Make the floes thicker ($t_{io} = 0.5$ m) and repeat the entrainment run. Compute
   $V_c$ first: do they still turn under? What about a slower current (lower `q`)?
4. Give the boom a realistic design load (`BoomLimit(design_load=15e3)`). Does it
   submerge within the run? Estimate with `static_boom_load` how thick the toe would
   have to be.
5. Add `UnderIceErosion(critical_velocity=0.5)` to the processes. Where does it thin
   the jam, and how does the boom load respond?
"""
    ),
]


NOTEBOOKS = {
    "01_kernels_and_interpolation": (KERNELS, ["riverice.kernels.gaussian", "riverice.sph"]),
    "02_neighbour_searches": (NEIGHBOURS, ["riverice.neighbours.heapsort"]),
    "03_viscous_plastic_law": (LAW, ["riverice.laws.viscous_plastic", "riverice.analytic"]),
    "04_boundary_treatments": (BOUNDARIES, ["riverice.boundaries.images", "riverice.sph"]),
    "05_static_jam_theory": (JAM_THEORY, ["riverice.analytic"]),
    "06_backwater_under_ice": (HYDRO, ["riverice.hydro.fem", "riverice.hydro.generators"]),
    "07_boom_study": (BOOM, ["riverice.processes", "riverice.hydro.fem", "riverice.inflow"]),
}


def available(modules: list[str]) -> bool:
    """True if every module in ``modules`` imports."""
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError:
            return False
    return True


def main() -> int:
    """Write each notebook whose required modules exist; report the others."""
    sys.path.insert(0, str(ROOT))
    for name, (cells, requires) in NOTEBOOKS.items():
        path = HERE / f"{name}.ipynb"
        if not available(requires):
            print(f"skipped {path.name}: needs {', '.join(requires)}")
            continue
        nb = nbformat.v4.new_notebook()
        nb.cells = [copy.deepcopy(cell) for cell in cells]
        for k, cell in enumerate(nb.cells):
            cell.id = f"{name[:2]}-{k:02d}"  # stable ids: regenerating gives no spurious diff
        nb.metadata["kernelspec"] = {
            "display_name": "Python 3",
            "language": "python",
            "name": "python3",
        }
        nb.metadata["language_info"] = {"name": "python"}
        nbformat.validate(nb)
        nbformat.write(nb, path)
        print(f"wrote {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
