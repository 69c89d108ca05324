"""Verification case: Hibler's law (eqs. 5-7, corrected 22-24) on its yield ellipse, and what
the critical stoppage (eq. 50) freezes.

Compared:

* the stresses of the ``"viscous-plastic"`` law for strain rates in every
  direction, above the viscosity cap, against the elliptical yield curve
  ``((s1 + s2 + P)/P)^2 + ((s1 - s2)/(P/e))^2 = 1`` (derived in
  :func:`riverice.laws.tensors.yield_ellipse_residual`);
* isotropic compression at yield against ``sigma = -P I`` (the strength P of
  eq. 7 is the isotropic compressive strength) and uniaxial compression
  against its closed form ``sigma_xx/P = -(1 + (1 + 1/e^2)^(1/2))/2``
  (-1.059 for e = 2);
* the stress each stoppage mode freezes for a slow uniaxial compression
  (below the cap): ``"plastic"`` and ``"isotropic"`` must lie on the ellipse;
  ``"paper"`` (as literally specified) lies inside it. For each frozen state
  the case reports the eq. 47 jam it would hold (rest stress ``-c P`` along
  the channel, :func:`riverice.analytic.jam_length_eq47`) for the paper's
  Fig. 3 ice volume: PAPER_NOTES pitfall 1, in numbers.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from riverice import analytic
from riverice.laws import (
    StrainRates,
    ViscousPlasticLaw,
    plastic_stress,
    principal_values,
    yield_ellipse_residual,
)
from riverice.parcels import Parcels
from riverice.verify import Case, CaseResult, Metric

ROUND_OFF = "exact in exact arithmetic; 1e-12 allows double-precision round-off"


def _rates(dudx, dudy=0.0, dvdx=0.0, dvdy=0.0) -> StrainRates:
    return StrainRates(
        *(np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in (dudx, dudy, dvdx, dvdy))
    )


def _freeze(mode: str, rates: StrainRates, pressure: float) -> np.ndarray:
    """Run the stoppage on one slow parcel; return the frozen (sxx, syy, sxy)/P_c."""
    law = ViscousPlasticLaw(stoppage=mode)
    parcels = Parcels.from_arrays(
        position=np.zeros((1, 2)),
        mass=1.0,
        smoothing_length=1.0,
        thickness=1.0,
        concentration=0.6,
        velocity=np.array([[4e-4, 0.0]]),
    )
    law.stress(rates, np.array([pressure]), parcels)
    if not parcels.critical[0]:
        raise RuntimeError(f"stoppage {mode!r} did not trigger for a slow, uniaxial parcel")
    return np.array([parcels.sxx_c[0], parcels.syy_c[0], parcels.sxy_c[0]]) / parcels.pressure_c[0]


def run(out_dir: Path, quick: bool) -> CaseResult:
    """Sample strain-rate directions, check the ellipse and corners, freeze, plot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    law = ViscousPlasticLaw(stoppage="off")
    e, dmin = law.e, law.delta_min
    p = 1000.0  # Pa; the law is homogeneous of degree 1 in P
    n_dir = 90 if quick else 720
    angles = np.linspace(0.0, 2 * math.pi, n_dir, endpoint=False)
    # directions in (D_I, D_II/e) space, magnitude Delta = 10 Delta_min (plastic) and
    # 0.3 Delta_min (viscous), rotated to a random frame to include shear
    rng = np.random.default_rng(1)
    frame = rng.uniform(0, math.pi, n_dir)
    results = {}
    for label, mag in (("plastic", 10 * dmin), ("viscous", 0.3 * dmin)):
        d1 = mag * np.cos(angles)
        d2 = e * mag * np.abs(np.sin(angles))
        # principal strain rates, then rotate by `frame`
        e1, e2 = 0.5 * (d1 + d2), 0.5 * (d1 - d2)
        c, s = np.cos(frame), np.sin(frame)
        exx = c * c * e1 + s * s * e2
        eyy = s * s * e1 + c * c * e2
        exy = c * s * (e1 - e2)
        rates = _rates(exx, exy, exy, eyy)
        sxx, syy, sxy = law.stress(rates, np.full(n_dir, p))
        results[label] = (sxx, syy, sxy, yield_ellipse_residual(sxx, syy, sxy, p, e))

    metrics = [
        Metric(
            "max |yield residual| above the cap (Delta = 10 Delta_min)",
            float(np.max(np.abs(results["plastic"][3]))),
            1e-12,
            reason=ROUND_OFF,
        ),
        Metric(
            "below the cap (Delta = 0.3 Delta_min): max |yield residual - (0.3^2 - 1)|",
            float(np.max(np.abs(results["viscous"][3] - (0.3**2 - 1.0)))),
            1e-12,
            reason="the capped law is eq. 5 scaled by Delta/Delta_min about -P/2, so its "
            "states lie on the ellipse shrunk by 0.3: residual 0.3^2 - 1 exactly; " + ROUND_OFF,
        ),
    ]
    iso = law.stress(_rates(-10 * dmin, dvdy=-10 * dmin), np.array([p]))
    metrics.append(
        Metric(
            "isotropic compression at yield: |sigma/P + I|",
            float(np.max(np.abs(np.array(iso)[:, 0] / p - [-1, -1, 0]))),
            1e-12,
            reason=ROUND_OFF,
        )
    )
    uni = law.stress(_rates(-10 * dmin), np.array([p]))[0][0] / p
    uni_exact = -0.5 * (1.0 + math.sqrt(1.0 + 1.0 / e**2))
    metrics.append(
        Metric(
            "uniaxial compression at yield: |sigma_xx/P - closed form|",
            abs(uni - uni_exact),
            1e-12,
            reason=ROUND_OFF,
        )
    )
    rest = law.stress(_rates(0.0), np.array([p]))[0][0] / p
    metrics.append(
        Metric(
            "capped law at rest: |sigma_xx/P + 1/2| (pitfall 1)",
            abs(rest + 0.5),
            1e-12,
            reason=ROUND_OFF,
        )
    )

    slow = _rates(-0.5 * dmin)  # slow uniaxial compression, delta = 0.5 delta_c
    frozen = {mode: _freeze(mode, slow, p) for mode in ("paper", "plastic", "isotropic")}
    expected_plastic = np.array(plastic_stress(slow, np.array([p]), e))[:, 0] / p
    metrics.append(
        Metric(
            "plastic stoppage: |frozen sigma/P - plastic sigma/P|",
            float(np.max(np.abs(frozen["plastic"] - expected_plastic))),
            1e-12,
            reason=ROUND_OFF,
        )
    )
    for mode in ("plastic", "isotropic"):
        res = yield_ellipse_residual(*frozen[mode], 1.0, e)
        metrics.append(
            Metric(
                f"{mode} stoppage: |yield residual| of the frozen state",
                abs(float(res)),
                1e-12,
                reason=ROUND_OFF,
            )
        )
    volume = analytic.ice_volume_per_width(0.6, 0.2, 4500.0)
    jam = {}
    for mode, f in frozen.items():
        length, toe = analytic.jam_length_eq47(
            volume, t_io=0.2, v_water=0.6, c_w=0.02, rest_stress_factor=-float(f[0])
        )
        jam[mode] = {
            "sigma_xx_over_P": float(f[0]),
            "sigma_yy_over_P": float(f[1]),
            "yield_residual": float(yield_ellipse_residual(*f, 1.0, e)),
            "jam_length_m": length,
            "toe_thickness_m": toe,
        }
    plain_len, plain_toe = analytic.jam_length_eq47(
        volume, t_io=0.2, v_water=0.6, c_w=0.02, rest_stress_factor=0.5
    )
    jam["no stoppage (rest -P/2)"] = {
        "sigma_xx_over_P": -0.5,
        "jam_length_m": plain_len,
        "toe_thickness_m": plain_toe,
    }

    # figure
    fig, ax = plt.subplots(figsize=(6.5, 6))
    th = np.linspace(0, 2 * math.pi, 400)
    a, b = np.cos(th), np.sin(th) / e
    ax.plot(0.5 * (a + b - 1), 0.5 * (a - b - 1), "k-", lw=1, label="yield ellipse")
    for label, marker in (("plastic", "o"), ("viscous", ".")):
        s1, s2 = principal_values(*results[label][:3])
        # both orderings of the principal values, so the figure is symmetric
        ax.plot(
            np.r_[s1, s2] / p,
            np.r_[s2, s1] / p,
            marker,
            ms=3,
            alpha=0.6,
            label=f"law, Delta = {'10' if label == 'plastic' else '0.3'} Delta_min",
        )
    for mode, m in (("paper", "s"), ("plastic", "^"), ("isotropic", "D")):
        s1, s2 = principal_values(*frozen[mode])
        ax.plot(s1, s2, m, ms=9, label=f"frozen by stoppage={mode!r}")
    ax.set(
        xlabel="s1 / P",
        ylabel="s2 / P",
        aspect="equal",
        title="Hibler's law (e = 2) in principal-stress space",
    )
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    path = out_dir / "yield_ellipse.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)

    notes = [f"e = {e}, Delta_min = {dmin} 1/s, {n_dir} strain-rate directions."]
    for mode, d in jam.items():
        notes.append(
            f"{mode}: sigma_xx/P = {d['sigma_xx_over_P']:.4f}; an eq. 47 jam held at "
            f"this rest stress (Fig. 3 ice volume 540 m^2) would be "
            f"{d['jam_length_m']:.0f} m long, {d['toe_thickness_m']:.2f} m at the boom."
        )
    return CaseResult(metrics=metrics, figures=[path], notes=notes, data={"frozen": jam})


CASE = Case(
    name="viscous_plastic_yield",
    description="Hibler's law against its yield ellipse (all strain-rate directions), the "
    "isotropic and uniaxial yield values, the -P/2 rest stress of the capped law, "
    "and the states each critical-stoppage mode freezes.",
    function=run,
)
