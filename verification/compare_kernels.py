"""Kernels: SPH interpolation error against resolution.

Every registered kernel interpolates the same smooth field,
``f(x, y) = sin(2 pi x / L) cos(2 pi y / L)`` on a periodic square of side L, from
parcels on a square lattice of spacing ``h`` with the paper's smoothing length
``l = h`` (``l = sqrt(Delta A)``, section 3.4). Two errors are measured at the parcels,
each as an L2 norm relative to the field's:

* the kernel estimate of ``f`` itself (eq. 16: ``sum_j f_j m_j / M_j W_kj``), and
* the gradient ``df/dx`` in the difference form of eqs. 25-28
  (``1/M_k sum_j m_j (f_j - f_k) dW_kj/dx``), with ``M`` from eq. 18.

The observed order is the least-squares slope of the error against ``h`` in log-log
over all the spacings (marked *not monotone* where the error does not fall at every
refinement: read the table's errors then, not the slope). A constant factor on a kernel
cancels in both estimates (``M`` of eq. 18 carries it too), so this comparison cannot see
a kernel's normalisation (``gaussian_circle`` and ``gaussian_renormalised`` give the same
rows), which the simulation does see: eq. 18's ``M`` sets ``N`` and the ice strength
(docs/theory.rst gives the Gaussian windows' sums over the parcel lattice).

What the figure teaches: at a fixed ratio ``l / h`` the field converges at second
order (the smoothing error, proportional to ``l^2``), but the gradient error stops
falling at a floor set by ``l / h`` and by the kernel -- the discretisation error of the
sum does not vanish when ``l`` and ``h`` shrink together. Kernels that are cut off
while still non-zero (the circular Gaussian at ``r = 2l``) have the highest floor,
because their gradient misses the jump at the cut. The full run (without ``--quick``)
adds ``l = 1.5 h``, where the floors drop.

Each kernel is used with its default parameters, its own support and search window
(the Gaussian of eq. 17 with the paper's square 4l x 4l window), so the kernels are
compared at equal ``l``, not at equal support radius.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

import riverice.kernels  # noqa: E402

SIDE = 1000.0  # m


def _value_and_gradient(kernel, dx, dy, r, l):
    """W and grad W of a kernel for separations (dx, dy), using its window if it has one."""
    value = kernel.value(dx, dy, r, l) if hasattr(kernel, "value") else kernel.w(r, l)
    gx, gy = kernel.gradient(dx, dy, r, l)
    return value, gx, gy


def lattice_errors(kernel, n: int, ratio: float = 1.0) -> tuple[float, float]:
    """Relative L2 errors of the interpolated field and of its x-gradient on an n x n lattice.

    Parameters
    ----------
    kernel : riverice.kernels.base.Kernel
        The kernel to test.
    n : int
        Parcels per side of the periodic square.
    ratio : float
        Smoothing length in units of the lattice spacing.

    Returns
    -------
    tuple of float
        ``(field error, gradient error)``.
    """
    h = SIDE / n
    l = ratio * h
    g = (np.arange(n) + 0.5) * h
    x, y = (a.ravel() for a in np.meshgrid(g, g, indexing="ij"))
    k = 2.0 * np.pi / SIDE
    f = np.sin(k * x) * np.cos(k * y)
    dfdx = k * np.cos(k * x) * np.cos(k * y)
    mass = np.full(x.size, h * h)  # unit mass density: m_j = M Delta A with M = 1

    factor = getattr(kernel, "search_radius_factor", kernel.support)
    square = getattr(kernel, "window", "circle") == "square"
    tree = cKDTree(np.column_stack([x, y]), boxsize=SIDE)
    pairs = tree.query_pairs(
        factor * l * (1 + 1e-9), p=np.inf if square else 2.0, output_type="ndarray"
    )
    i, j = pairs[:, 0], pairs[:, 1]
    dx = (x[i] - x[j] + SIDE / 2) % SIDE - SIDE / 2  # minimum image
    dy = (y[i] - y[j] + SIDE / 2) % SIDE - SIDE / 2
    r = np.hypot(dx, dy)
    w, gx, _ = _value_and_gradient(kernel, dx, dy, r, np.full(r.shape, l))
    w0 = float(np.asarray(_value_and_gradient(kernel, 0.0, 0.0, 0.0, l)[0]))

    density = mass * w0 + np.bincount(i, mass[j] * w, x.size) + np.bincount(j, mass[i] * w, x.size)
    vol = mass / density
    interp = f * vol * w0 + np.bincount(i, f[j] * vol[j] * w, x.size)
    interp += np.bincount(j, f[i] * vol[i] * w, x.size)
    # gradient w.r.t. the first point; for the pair seen from j the separation flips sign
    grad = np.bincount(i, mass[j] * (f[j] - f[i]) * gx, x.size)
    grad += np.bincount(j, mass[i] * (f[i] - f[j]) * (-gx), x.size)
    grad /= density

    def rel(a, b):
        return float(np.sqrt(np.mean((a - b) ** 2) / np.mean(b**2)))

    return rel(interp, f), rel(grad, dfdx)


def main(argv: list[str] | None = None) -> int:
    """Run the comparison, write the figure and ``summary.md``; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer resolutions (docs build)")
    parser.add_argument("--output", type=Path, default=Path("out/compare_kernels"),
                        help="folder for the figure and the tables (default: "
                        "out/compare_kernels, relative to the current folder)")
    args = parser.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)

    names = riverice.kernels.available()
    if not names:
        parser.error("no kernel is registered")
    sizes = [8, 16, 32, 64] if args.quick else [8, 16, 32, 64, 128, 256]
    ratios = [1.0] if args.quick else [1.0, 1.5]
    spacing = np.array([SIDE / n for n in sizes])
    lines = []
    for ratio in ratios:
        results = {}
        for name in names:
            kernel = riverice.kernels.get(name)()
            results[name] = np.array([lattice_errors(kernel, n, ratio) for n in sizes])
        fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharex=True)
        titles = ["field f (eq. 16)", "gradient df/dx (eqs. 25-28)"]
        for col, (ax, title) in enumerate(zip(axes, titles, strict=True)):
            for name, errs in results.items():
                ax.loglog(spacing, errs[:, col], "o-", label=name)
            anchor = min(errs[0, col] for errs in results.values())
            ax.loglog(spacing, anchor * (spacing / spacing[0]) ** 2, "k:", label="slope 2")
            ax.set_xlabel(f"lattice spacing h (m), l = {ratio:g} h")
            ax.set_ylabel("relative L2 error")
            ax.set_title(title)
            ax.grid(True, which="both", alpha=0.3)
        axes[0].legend(fontsize=8)
        fig.suptitle(f"SPH interpolation on a periodic {SIDE:.0f} m square, l = {ratio:g} h")
        fig.tight_layout()
        fig.savefig(args.output / f"kernels_interpolation_error_l{ratio:g}h.png", dpi=110)
        plt.close(fig)

        lines += [
            f"Smoothing length l = {ratio:g} h; errors at the finest spacing "
            f"h = {spacing[-1]:.1f} m; observed orders fitted (least squares in log-log) over "
            f"all {len(spacing)} spacings, marked *not monotone* where the error does not "
            "fall at every refinement (a floor, or a cancellation at one spacing: read the "
            "figure, not the number).",
            "",
            "| kernel | field error | observed order | gradient error | observed order |",
            "|---|---|---|---|---|",
        ]
        for name, errs in results.items():
            cells = []
            for col in (0, 1):
                # error ~ h^p: p is the slope of log(error) against log(h)
                order = np.polyfit(np.log(spacing), np.log(errs[:, col]), 1)[0]
                falls = bool(np.all(np.diff(errs[:, col]) < 0))  # spacing decreasing
                cells.append(f"{errs[-1, col]:.2e} | {order:.2f}"
                             + ("" if falls else " (not monotone)"))
            lines.append(f"| `{name}` | {cells[0]} | {cells[1]} |")
        lines.append("")
    summary = "\n".join(lines)
    (args.output / "summary.md").write_text(summary)
    print(summary)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
