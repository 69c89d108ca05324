"""Fig. 4 of the paper: a static jam at a boom WITH bank friction, against eqs. 48-49.

Set-up (section 4, the Fig. 3 case with bank friction on): channel 5000 m x
500 m, uniform current 0.6 m/s, no wind, no slope, a boom 500 m from the
downstream end holding all ice; 900 parcels of 50 m x 50 m, t_io = 0.2 m,
N = 0.6, from the upstream end to the boom; C_w = 0.02; bank friction of
eq. 40 with tan(phi_B) = 1.04 on both banks (and on the boom), phi = 46 deg.
Every physical parameter is an argument of :func:`simulate_bank_jam`.

Method choices: the Fig. 3 case's (viscous-plastic law, Delta_min = 1e-7 1/s,
smoothing-length floor l_0, implicit velocity step, and its numerical choices
:data:`CASE_METHOD`: the 6l x 6l kernel window, Courant number 0.3, zig-zag
damping 20 s; :func:`simulate_bank_jam`'s defaults keep the paper's window,
Courant 1.0 and 60 s),
the boundary treatment under test (default: the method of images with its
minimum image depth 0.5 l against pitfall 4, and no simulator wall stand-off,
so that each boundary treatment stands on its own in the comparison script),
and two choices for friction at rest that Fig. 3 does not need (see "Why" below):
Coulomb stick-slip at the walls (``stick_slip=True``: a parcel pressing on a
bank is held by static friction up to F_N tan(phi_B), not by the stoppage)
and the stoppage ``"pariset-hausser"`` (rest state -P along the water drag,
-K P across, K = 1 - sin(phi), with a shear resistance in that frame).

Checks beside the two sets, on the quick geometry in both modes: the mechanism check
(the rest state's lateral stress ratio K = :data:`MECHANISM_K`, against the eq. 48 form
with mu = tan(phi_B) K) and the threshold check (the paper set with every rest-state
threshold halved, :data:`THRESHOLD_CHECK`, against eq. 48 with the same target: the answer
must not hang on the stoppage's numerical thresholds).

Rest criterion: largest parcel speed below 0.5 mm/s (after 600 s) or
``t_max`` (default 6 h); the notes say which, and a metric holds the case to it.
As stopped parcels are held at V = 0, "at rest" does not prove equilibrium:
:func:`force_balance` reports the force residual of the final state (the Fig. 3
case's, with the bank friction allowed up to its capacity).

Measures: the jam head x_h as in Fig. 3 (mean x of the upstream-most row minus
half the distance to the second row); the width-averaged thickness profile
(parcel thicknesses binned in x); relative L2 and L-infinity of the parcel
thicknesses against eq. 48 at x_j = x - x_h over the jam body
(size <= x_j <= L - size); the thickness reached just upstream of the boom
(mean over the second row from the boom) against eq. 48 there and against the
asymptote t_eq of eq. 49; the jam length against the ice-volume length of
eqs. 48-49. Eq. 48 is a continuum solution with t = 0 at the head; the SPH
jam cannot be thinner than t_io, so the first parcel size is left out of the
body.

Why the rest state matters (measured; docs: theory, "Bank friction at rest"):
eqs. 48-49 assume that the jam's shear carries the drag of the whole width to
the banks, where a Coulomb friction proportional to the lateral stress holds
it: the bank takes mu_1 P N t per unit length, mu_1 = tan(phi)(1 - sin(phi))
read as bank friction tan(phi) times lateral stress (1 - sin(phi)) sigma_xx.
With the Fig. 3 choices (stoppage freezing -P I, every stopped parcel held at
V = 0) the SPH jam cannot do that: the held bank rows are anchors, so at rest
the bank friction uses about 1.5 % of its capacity; while the jam creeps, its
critical parcels carry no shear (-P I; a frozen plastic state does not respond
either), so the interior slides past the bank rows and compacts until the
pressure gradient alone balances the drag: the profile follows the
frictionless eq. 47 (paper set, 6 h: L2 3.0 % against eq. 47, 19.9 % against
eq. 48; stoppage "plastic": 16.2 %). The two choices above remove both
causes: the bank rows are Coulomb contacts solved in the implicit step
(:func:`riverice.integrators.implicit.solve_stick_slip`), and the rest state
has a shear resistance and the lateral stress K P, so the bank coefficient of
the SPH jam is tan(phi_B) K (= mu_1 when tan(phi_B) = tan(phi): 1.04 against
tan 46 deg = 1.036). What then sets the SPH jam's bank coefficient is the
weaker of that capacity and the ice's own shear strength (parcels shearing
faster than delta_c are not critical; Hibler's ellipse caps their shear near
P/4): measured on the quick geometry before the wall normal hold (2026-12-17),
K = 0.6 still fit mu = 0.29 and K = 0.15 fit mu = 0.21 (capacity 0.16); with the
hold (the report of 2026-12-22) K = 0.15 fits mu = 0.23, and the mechanism check
(K = 0.15 against the eq. 48 form for mu = tan(phi_B) K = 0.156, ``l2_vs_designed``)
misses its 5 %: 6.9 % (6.5 % on 2026-12-24, round-off apart). For the paper's
parameters both limits are close to
mu_1 = 0.29, which is why the jam follows eq. 48; ``mu_fit`` reports the
best-fitting coefficient of every run. Stopped parcels are held at rest
(the paper's 0.5 mm/s, ``stop_speed``), except the bank contacts; with no
parcel held (``stop_speed=1e-12``) the quick jam came out a little closer
(L2 5.3 % against 6.0 %) but the paper-size jam kept parcels moving at up
to 0.7 m/s near the end of 6 h (Courant 1.0).
Eq. 48 starts from t = 0 at the
head (a continuum); the SPH jam cannot be thinner than t_io, so its head is
thicker (``l2_vs_eq48_from_t_io``: eq. 48 started from t_io, a diagnostic).

Held, not balanced, at rest (measured, 2026-12-17; quick geometry unless stated,
Courant 1.0 and the paper's window where not stated). The rest state's shear
resistance is viscous (``2 eta_c eps_dn``): it carries the drag to the banks
while the jam creeps and vanishes when the parcels stop. The bank friction then
carries at most what it carried during the creep: its share of the total drag
peaks at 52 % (50-56 % of its capacity) at t = 2800-4300 s, near eq. 48's 49 %
for this jam, and falls to 30 % at rest; the stick-slip contacts switch 0-5
times a step (497 switches in 694 steps, all stuck at rest): no chattering.
At rest the interior parcels are held by the stoppage, not by their stresses:
force residual rms 0.43 of the drag load on the interior parcels, 0.00 on the
wall contacts (their friction balances them within its capacity), the internal
force of the body balancing half its drag (paper set: 0.77, 0.002, 0.43). Let go
(hold removed after rest), the interior stays near rest (rms speed 0.1-0.3
mm/s: the viscous shear takes the load again at a slow creep). Two consequences:

* Not at rest (the paper set's 1.6-2.9 mm/s at 6 h, the quick jam's late rest):
  the parcels still moving are the wall contacts, which the stoppage did not
  hold (``stick_slip``; since 2026-12-17 it holds them normal to the wall, see
  "Wall parcels held across the bank" below). With the paper's 4l x 4l window the last of them are a
  clumped pair of boom parcels (0.3 m apart, l = 25 m, 17.7 m from the boom)
  moving apart normal to the boom at +-1.5 mm/s until a force jump of 1e-3 m/s^2
  at the window edge throws them back at 3.6 mm/s (a relay cycle of 11 steps,
  pitfall 7 of the Fig. 3 case); with the 6l x 6l window they are bank contacts
  creeping towards their images at 0.5-0.6 mm/s, slowed by the viscous rest
  shear. Parcels this close (a neighbour within 1 m: 54 of 288 in the quick jam,
  133 of 900 in the paper-size jam with the 4l window; 6 of 288 with the 6l
  window) move relative to each other almost unseen by the SPH sums (the
  Gaussian's gradient vanishes at r -> 0). The quick configuration's former
  4000 s ended while the jam was still forming (head parcels at 5 cm/s).
* Where the profile error comes from: stopped parcels are held for good
  (``release="never"``), and the bank friction shelters the toe, so the toe stops
  while the jam is still growing. Paper set (6 h, 4l window, Courant 1.0): the
  downstream fifth stopped at t = 6160 s (median) with the jam 400 m long (918 m
  at the end) and grew only 4.5 % thicker after; it is 9 % thinner than eq. 48
  (1.17 m against 1.32 m near the boom) and holds 69 % of the squared error
  (L2 6.5 %). With a 10x lower stop speed the thickness near the boom at 9700 s
  was 1.22 m instead of 1.14 m (that run was cut short). The quick jam (B = 150
  m) is closer to t_eq and less sensitive: its toe also stopped early (at 3460 s,
  jam 176 m of 379 m) but ends within 1 % of eq. 48 near the boom; its error is a
  uniform 4 % excess thickness (best-fitting mu 0.26-0.27 instead of 0.29) and
  the head (first 75 m: 18 % of the squared error, t_io floor).
  Bank-adjacent parcels and the centre share the error in proportion to their
  number (25 % of the squared error in a third of the parcels).

Tried and not kept: a rate-independent, elastic-plastic rest shear (shear
modulus P / 1e-3, Mohr-Coulomb cap 0.288 P, backward Euler in the implicit
step) that would stay at rest: its plastic branch, explicit, chatters (quick:
55 mm/s at 16000 s, L2 36 %; with the elastic tangent kept at the cap 7.3 mm/s,
L2 8.1 %); without the hold every variant rattled at 1-20 cm/s. The standard
leapfrog position update (``r += dt V^(n+1/2)``, neutral for an oscillation,
instead of eq. 35's mean velocity) did not change the outcome (at rest at 6950
s against 7390 s, L2 5.8 % against 4.8 %).

Wall parcels held across the bank (``LeapfrogImplicit(hold_stopped_at_walls=True)``, the
default since 2026-12-17): a stopped parcel at a bank is left to the bank's friction
along the bank only; across it the stoppage holds it, as it holds every other stopped
parcel. Before, its normal velocity was free while its stress was frozen at the critical
state, and the paper-size jam's wall parcels crept across the banks at 0.6-1.3 mm/s from
6 h to 12 h with every parcel stopped (below). The quick runs with the hold (the
verification report's run, 2026-12-17, 1098 s wall for the three): paper set at rest at
8466 s (2877 steps), L2 3.63 %, Linf 9.2 %, length -4.2 %, near the boom -0.3 %,
best-fitting mu 0.28, forming bank share 0.50 (eq. 48's 0.48); other set at rest at 4659
s (1475 steps), L2 6.15 %, Linf 14.3 %, length -6.7 %, near the boom +7.1 %, mu 0.23,
forming share 0.39 (eq. 48's 0.39), 1.79 channel widths; mechanism check at rest at 8332
s, L2 6.5 % against the eq. 48 form for mu = 0.156, best fit mu 0.22. The hold moved the
other set from L2 7.7 % to 6.2 % (mu_fit 0.19 to 0.23) and left the paper set and the
mechanism check where they were. The paper-size paper set with the hold (:data:`PAPER`,
full mode, one core, 2026-12-17, in resumed pieces): at rest at t = 51570 s (14.3 h,
9171 steps, about 8600 s CPU); L2 5.03 %, Linf 18.5 %, length +0.1 %, near the boom
-11.0 % (1.18 m against 1.33 m), best-fitting mu 0.36, drag held by the stoppage 45 %.
Its last moving parcels were no longer wall parcels: at 8.6 h, ten critical, unstopped
parcels inside the jam 125-290 m from the boom crept through the held jam at a
near-constant 0.5-1.2 mm/s (the fastest slowing with a time constant of 1.7e4 s; seven
still unstopped at 12.8 h, at 0.53-0.71 mm/s), hence :data:`FULL_T_MAX`. The creep is
the rest shear's viscosity giving way, not a lack of stiffness: from the 12.8 h state
with delta_min 1e-8 instead of 1e-7 (the rest state's shear viscosity P / (2 e^2
delta_min) ten times higher) the seven moved at 0.05-0.07 mm/s, a tenth, and stopped at
the next step (a diagnostic; the case keeps the Fig. 3 case's 1e-7). The full-size other
set with the hold (:data:`OTHER`, 3 h, as the full mode runs it; 1612 s CPU): at rest at
9447 s (2722 steps), L2 4.11 %, Linf 9.0 %, length -3.2 %, near the boom +5.7 %, mu_fit
0.25, 1.38 channel widths: within the targets the case sets for it. The numbers below
were measured before the hold (the aspect-ratio study's were rerun with it).

Round-off (measured 2026-12-22): with the rest-state shear in the compiled Jacobian and
the stick-slip solve through the Schur complement (the same equations; velocities equal
to 1e-13 after one step) the quick paper set came to rest at 6802 s (2272 steps, 133 s
CPU) with L2 4.32 %, Linf 9.0 %, length -4.2 %, near the boom -1.1 %, mu_fit 0.27,
instead of 8466 s and 3.63 %; the other set at 5443 s, L2 5.96 %; the mechanism check L2
6.85 %; the threshold check L2 7.45 % instead of 6.1 %. verification/fig4_roundoff.py
runs the quick paper set 14 times with round-off changes only (the bordered solve;
initial lateral positions times 1 + 1e-15 z): L2 3.87-5.06 %, mu_fit 0.26-0.28, at rest at
5784-7875 s, 12 of 14 within 5 %. The runs part at a discrete stoppage event (in lockstep,
at step 728 a corner parcel at the boom is stopped in one run and not in the other), so
every single-run number of this case and of its studies is resolved to about one point
of L2 and 0.02 of mu_fit (docs/verification.rst, "round-off and the rest state").
verification/fig4_shear_strength.py records the shear near the bank while the jam forms:
the plain-law parcels of the wall row carry 0.14-0.17 P (the ellipse's cap P/(2e) is
0.25 P), the held ones 0.53-0.75 P (the rest state has no shear cap), and the fitted
coefficient ranks with the plain-law shear (1.6 times it), not with the held shear: the
rest state's Delta_min ten times higher or lower moves the held shear to 0.37 or 2.48 P and
leaves mu_fit at 0.27.

With :data:`CASE_METHOD`, quick geometry, to rest (measured 2026-12-17, before the wall
normal hold; CPU time of each run at load 4-5): paper set at 8817 s (2847 steps, 326 s
CPU), L2 3.7 %, Linf 8.3 %, length -4.3 %, near the boom -0.7 %, force residual rms 0.34
(interior 0.42, largest 1.41), drag held by the stoppage 23 %; other set at 6882 s (2114
steps, 462 s CPU), L2 7.7 %, length -8.2 %, near the boom +10.0 %, best-fitting mu 0.19
against tan(phi_B) (1 - sin phi) = 0.30, bank friction 29 % of its capacity; mechanism
check (K = 0.15) at 13216 s (4044 steps, 465 s CPU), L2 6.5 % against the eq. 48 form
with mu = 0.156 (best fit mu 0.20), length -7.5 %; its banks carried 0.40 of the drag
while it formed (the share of an eq. 48 balance with mu = 0.23, not 0.156) and 0.25 at
the end (mu 0.12): K acts only in the rest state, and while the jam forms its parcels
follow the plain viscous-plastic law, whose lateral stress is not K P, so the banks'
capacity then is not the designed one (measured 2026-12-17, the verification report's
run). Paper-size paper set (:data:`PAPER`, 900 parcels of 50 m, as the full mode runs
it; measured 2026-12-17, 4842 s CPU, 5746 s wall, one core): not at rest at t_max = 6 h
(4004 steps, 3.1 mm/s; 856 of 900 parcels stopped), L2 5.02 % (target 5 %), Linf 17.7 %,
length -0.4 % (916 m against 920 m), near the boom -8.9 % (1.21 m against 1.33 m; 73 %
of t_eq = 1.65 m), best-fitting mu 0.35 (L2 4.2 %; the jam is thinner than eq. 48
towards the boom, not thicker), bank stress ratio 0.280, bank friction 43 % of its
capacity, force residual rms 0.51 (wall contacts 0.000, interior 0.57, largest 2.57),
drag held by the stoppage 32 %; the toe (downstream fifth) stopped at a median 8833 s
with the jam 617 m long; P_c/P 0.96. While it formed: L2 5.4 % at 9714 s, 4.9 % at 12074
s, 5.0 % at 16821 s and at the end (the toe's shortfall near the boom -12 %, -8 %, -10
%, -9 %). It misses L2 by 0.02 %, Linf (15 %), the thickness near the boom (5 %) and the
rest criterion. Resumed from its 6 h state to t_max = 12 h (measured 2026-12-17: 3642
steps more, 7646 in all, 3312 s CPU more, 8154 s in all): still not at rest (0.96 mm/s;
all 900 parcels held, the fastest being wall contacts moving normal to the bank at
0.5-1.3 mm/s, which the stick-slip contacts do not stop), L2 4.96 %, Linf 17.7 %, length
-0.4 %, near the boom -7.6 % (1.22 against 1.33 m), mu_fit 0.35, bank friction 22 % of
its capacity, drag held by the stoppage 42 %. Six more hours moved the profile by less
than the targets' margins: it still misses Linf, the thickness near the boom and the
rest criterion. The full-size other set (:data:`OTHER` with :data:`CASE_METHOD`, t_max 3
h, as the full mode runs it: 750 parcels of 30 m, 10 across a 300 m channel; measured
2026-12-17, 2701 s CPU): at rest at 10004 s (2875 steps, 0.46 mm/s), L2 4.78 %, Linf 9.4
%, length -3.5 %, near the boom +6.6 % (1.53 against 1.43 m), best-fitting mu 0.23, a
jam of 1.37 channel widths; within the L2, length and rest targets the case sets for it.
The mu of 0.23 fits the short-jam trend below; the L2 passes because so short a jam is
still on the rising part of eq. 48, where mu matters less.

Why the other set's bank coefficient is low (diagnosed 2026-12-17, quick geometry,
:data:`CASE_METHOD`; short runs stopped before rest, 76-150 s CPU each, and the
force-balance diagnostics of their partly formed jams). One factor at a time, at step 1500:
(a) the current alone (V 0.8 m/s, phi 46 deg, tan(phi_B) 1.04; t = 4239 s, 15 mm/s): L2
6.5 %, best-fitting mu 0.22, length -6.9 %, near the boom +5.6 %; (b) the friction angle
alone (V 0.6 m/s, phi 40 deg, tan(phi_B) = tan 40 deg; t = 5087 s, 10 mm/s): L2 4.7 %, mu
0.26, length -5.4 %, near the boom +6.6 %. Resumed from step 1400 to rest (about 550 s
and 275 s CPU in all): (a) at rest at 9138 s (3015 steps), L2 6.3 %, Linf 10.7 %, length
-6.8 %, near the boom +6.9 %, mu 0.22; (b) at rest at 6475 s (1849 steps), L2 4.7 %, Linf
10.7 %, length -5.6 %, near the boom +7.0 %, mu 0.26 (P_c/P 0.988 in both). Against: both
(the other set) mu 0.20 at step 1100 and 0.19 at rest, and neither (the paper set) 0.27 at
rest. So the current carries most of the deficit (0.27 -> 0.22) and the friction angle a
little (-> 0.26); (b) alone would pass L2 but not the length (5 %) target.
What does not set it: (c) the bank's Coulomb capacity -- at steps 800-1500, in every set,
at most 6 of 34-123 wall contacts were at capacity, and at rest the balance needs 14 % of
it (other set); (d) the early-stopped toe -- the toe was already too thick when it stopped
(other set: 1.19 m next to the boom at t = 2267 s, its downstream fifth stopped at a median
2272 s, 1.20 m at rest, eq. 48 1.09 m; (a): 1.05 m at 2630 s, stopped at 2633 s). What
does: the profile is built before the rest state applies. The critical parcels had 97-99 %
of their final strength (``strength_at_critical``, P_c/P, i.e. of their thickness) when
they turned critical, so their thickness came from the plain viscous-plastic law while they
still moved, and there the ice passes little shear to the banks: inside the bank row the
plastic (not yet critical) parcels carry |sigma_xy| = 0.06-0.08 P at sigma_xx = -0.87 P
(the critical ones 0.25-0.40 P, the bank row 0.13-0.20 P plastic, 0.31-0.36 P critical;
eq. 48's balance needs 0.29-0.30 P), in all three sets at steps 1000-1400. Hibler's ellipse
(e = 2) is the same limit in units of P for every set, and P_c/P is alike in (a), (b) and
the other set (0.97-0.99).

At the case's thresholds on 25 m parcels it looks like the jam's aspect ratio, not the
current (verification/fig4_aspect_ratio.py, 55 runs on the quick geometry with
:data:`CASE_METHOD`, each to rest, measured 2026-12-17 and 18 with the wall normal hold;
records in docs/measured/fig4_aspect_ratio.*, tables and discussion in
docs/verification.rst). Runs posing the same problem at two currents (t_io / V equal) give
the same jam (V 0.6 m/s, t_io 0.15 m: L/B 1.98, mu_fit 0.24, L2 6.1 %; V 0.8 m/s, t_io 0.2
m: 1.97, 0.22, 6.6 %), and the fitted coefficient is 0.26-0.28 for jams longer than about
2.25 channel widths and 0.22-0.24 at 1.8-2.0 widths; the short jams are thicker than eq.
48 in every bin of their body. The other set misses because its jam is 1.79 widths long
(with t_io 0.3 m, 2.43 widths: L2 5.7 %).

But that trend belongs to the stoppage's thresholds and the parcel size (measured
2026-12-18). With every dimensional threshold of the rest state times f (the critical
speed 1 mm/s and delta_c 1e-4 1/s of eq. 50, the stop and rest speeds 0.5 mm/s, Delta_min;
the damping time divided by f), the fitted coefficient rises with f in every problem, with
no plateau above f = 1: the paper set 0.24 / 0.28 / 0.31 / 0.37 / 0.42 at f = 0.5 / 1 /
4/3 / 2 / 3 (0.22 at f = 0.25, still creeping at 16000 s). L2 is least where it crosses
mu_1, at f = 4/3 (paper set 3.0 %, other set 4.4 %, V 0.6 with t_io 0.15 3.4 %). Below
f = 1 it falls more slowly and the problems draw together whatever their L/B (mu_fit
0.22-0.24 at f = 0.5, L2 5.9-6.3 %, the paper set's included; 0.20-0.22 at f = 0.25,
L2 6.8-7.4 %), without levelling off. Higher thresholds catch the ice
earlier, in a longer and less consolidated jam that the rest state then holds. The
zig-zag damping alone moves it less (without damping, the paper's method: mu_fit
0.22-0.25). One threshold at a time on the other set (x 4/3): the speeds change nothing
(L2 6.0 %), the damping time gives 4.9 %, delta_c 5.3 %. The parcel size acts through
the same thresholds (a velocity difference across a parcel is a strain rate of about
dV / l): the paper set fits 0.24 / 0.28 / 0.33 on 18.75 / 25 / 37.5 m parcels (L2 6.3 /
3.6 / 3.9 %), 0.27 and 0.31 with the thresholds scaled to keep delta_c l fixed (x 4/3
and x 2/3), and 0.36 at the paper's size (50 m parcels), which is 11 % thin at the boom
as the quick paper set is at f = 2. So the quick paper set's pass, and the passes with
the thresholds scaled with the current (x 4/3 for the 0.8 m/s sets, the candidate of the
first measurement), are where the thresholds stop the jam before it has consolidated;
neither is adopted. The jam left to consolidate fits mu 0.20-0.24 with the paper's
ellipse (f = 0.25-0.5), 17-33 % below mu_1, in every problem tried, still falling slowly
as the thresholds are lowered. The Fig. 3 jam, without bank friction and its rest shear,
does not depend on them (L2 2.0-2.3 % against eq. 47 at f = 0.25-3 on 25 m parcels;
verification/fig3_thresholds.py).

It is not the bank friction: while the jams form (the steps with 25-90 % of the parcels
critical, median) the banks carry the share of the drag of an eq. 48 balance with mu =
0.23-0.33 (``mu_from_share_forming``; 0.39 of the drag for the other set against eq.
48's 0.39), with no trend in L/B, and at the end less (mu 0.07-0.13: the held parcels
take part of the drag). The short jam's thickness is built while it forms (P_c/P 0.99 at
turning critical), so its excess is in how thick the ice gets for the force it carries
then, and how far it consolidates before the stoppage catches it is the thresholds'
(above). Not the rest state's viscosity (the other set with delta_min
1e-8: L2 6.0 %, mu_fit 0.23; 1e-6: 6.5 %, 0.21, its last parcels still creeping at 0.501
mm/s at 16000 s), nor the boom's friction (banks only, the study's
``FrictionlessBoomImages``: L2 7.0 %, mu_fit 0.21, the banks' forming share 0.22 instead
of 0.39). At e = 2 the fitted coefficient follows the thresholds in units of the
parcel size (above). It also follows the ice's own shear strength, the yield ellipse of
eq. 6 (``law_options=dict(e=...)``, diagnostics, not the paper's method): 0.15-0.21 at
e = 2.5, 0.22-0.28 at the paper's 2, 0.33-0.35 at 1.5 (paper set L2 4.8 %, other set
3.8 %: both within 5 %) and 0.33-0.39 on the ellipse through the rest state (e 1.334 and
1.453: the other set passes, 4.4 %, the paper set overshoots, 6.6 %). The case keeps the
paper's e = 2; choosing e to pass would be tuning.

Release of a loaded parcel (``release="load"``, the law's option: a stopped
parcel is let go when the force holding it exceeds its own drag at rest, i.e.
when the jam pushes it), measured 2026-12-17 on the quick geometry with
:data:`CASE_METHOD`: not used. It keeps the jam moving: max speed 18.6 mm/s at
t = 7050 s (2400 steps; run stopped there) against 2.0 mm/s at 7245 s with
``release="never"``, because the jam at rest holds parcels beyond their own drag
(largest holding force over the body 1.41 times the parcel's drag in the
``"never"`` run at rest), so released parcels stop and are released again.
"""

from __future__ import annotations

import math
import sys
import textwrap
import time
from pathlib import Path

import numpy as np

from riverice import analytic
from riverice.boundaries import BOUNDARIES
from riverice.constants import GRAVITY, RHO_ICE, RHO_WATER
from riverice.io.atomic import atomic_write_bytes
from riverice.verify.case import Case, CaseResult, Metric

PAPER = dict(
    length=5000.0,
    width=500.0,
    boom_from_end=500.0,
    current=0.6,
    c_w=0.02,
    t_io=0.2,
    concentration=0.6,
    max_concentration=0.6,
    friction_angle_deg=46.0,
    bank_friction=1.04,
    parcel_size=50.0,
)
"""The paper's Fig. 4 parameters (SI units; angles in degrees)."""

OTHER = dict(
    PAPER,
    length=2500.0,
    width=300.0,
    boom_from_end=250.0,
    current=0.8,
    friction_angle_deg=40.0,
    bank_friction=round(math.tan(math.radians(40.0)), 4),
    parcel_size=30.0,
)
"""A non-paper set: narrower, faster, lower friction angle, shorter."""


def boundary_for(name: str, bank_friction: float, **options):
    """The boundary treatment ``name`` with bank friction ``tan(phi_B)`` and ``options``."""
    return BOUNDARIES.create(name, friction_coefficient=bank_friction, **options)


_TREATMENT_COUNTERS = ("crossings", "crossed_ids", "guard_actions", "guarded_ids")
"""What a boundary treatment counts over a run (:func:`simulate_bank_jam` reports it)."""


def simulate_bank_jam(
    *,
    length=5000.0,
    width=500.0,
    boom_from_end=500.0,
    current=0.6,
    c_w=0.02,
    t_io=0.2,
    concentration=0.6,
    max_concentration=0.6,
    friction_angle_deg=46.0,
    bank_friction=1.04,
    parcel_size=50.0,
    boundary="images",
    boundary_options=None,
    wall_standoff=0.0,
    delta_min=1e-7,
    stoppage="pariset-hausser",
    stick_slip=True,
    integrator="leapfrog-implicit",
    t_max=6 * 3600.0,
    rest_speed=5e-4,
    damping_time=60.0,
    max_steps=None,
    progress=None,
    courant=1.0,
    fill_from=0.0,
    lateral_stress_ratio=None,
    stop_speed=5e-4,
    kernel_truncation=2.0,
    release="never",
    law_options=None,
    integrator_options=None,
    checkpoint=None,
    checkpoint_every=300.0,
    on_simulation=None,
    observers=(),
) -> dict:
    """Run the Fig. 4 jam with the given boundary treatment and measure it (SI units).

    ``kernel_truncation``: half-width of the Gaussian's square window in units of l
    (2, the default = the paper's 4l x 4l window; 3 = the Fig. 3 case's 6l x 6l window,
    which the verification case uses, :data:`CASE_METHOD`).
    ``law_options``: further keyword arguments of
    :class:`~riverice.laws.ViscousPlasticLaw` (e.g. ``critical_speed`` in m/s and
    ``critical_strain_rate`` in 1/s of the critical stoppage).
    ``integrator_options``: further keyword arguments of the integrator (e.g.
    ``hold_stopped_at_walls`` of :class:`~riverice.integrators.LeapfrogImplicit`).

    ``checkpoint``: a file (path) for runs of hours. The state and the run's records (the
    history behind the toe-stop and bank-share measures, the boundary treatment's
    crossing counters, the CPU and wall time so far) are pickled there every
    ``checkpoint_every`` s of CPU time and at the end, atomically; a call with the same
    arguments (``t_max``, ``max_steps`` and ``progress`` may differ) continues from it,
    and gives the numbers of an uninterrupted run. A checkpoint written with other
    arguments is refused (ValueError naming them); None (default): no checkpoint.

    ``on_simulation``: called with the :class:`~riverice.simulation.Simulation` once it
    is built, before it runs (benchmarks step it further; None: nothing).
    ``observers``: callables ``obs(sim)`` called after every step (studies record the
    jam while it forms; they cannot change the run). Neither is part of a checkpoint's
    arguments.

    Returns a dict of measured numbers (see module docstring) and arrays
    (final positions, velocities, stopped flags and thicknesses, the binned profile);
    ``resumed_from_step`` is the step a checkpointed run continued from (0: fresh).
    ``progress``, if given, is called with a line of text every 100 steps.
    """
    import pickle

    if not checkpoint_every > 0:
        raise ValueError(f"checkpoint_every = {checkpoint_every!r} s; allowed: > 0")
    # every argument that shapes the run (all but t_max, max_steps, progress, checkpoint*)
    run_key = repr(sorted(
        (k, v) for k, v in locals().items()
        if k not in ("t_max", "max_steps", "progress", "checkpoint", "checkpoint_every",
                     "on_simulation", "observers", "pickle")))
    from riverice.forces import ExternalForces
    from riverice.geometry.channel import Channel
    from riverice.hydro.prescribed import UniformCurrent
    from riverice.integrators import INTEGRATORS
    from riverice.kernels.gaussian import Gaussian
    from riverice.laws import ViscousPlasticLaw
    from riverice.simulation import Simulation, lattice_parcels

    x_boom = length - boom_from_end
    channel = Channel.straight(length, width, booms_at=(x_boom,))
    parcels = lattice_parcels(fill_from, x_boom, 0.0, width, parcel_size, t_io, concentration)
    law = ViscousPlasticLaw(
        delta_min=delta_min,
        stoppage=stoppage,
        lateral_stress_ratio=lateral_stress_ratio,
        stop_speed=stop_speed,
        release=release,
        friction_angle_deg=friction_angle_deg,
        max_concentration=max_concentration,
        **(law_options or {}),
    )
    treatment = boundary_for(
        boundary, bank_friction, **dict(dict(stick_slip=stick_slip), **(boundary_options or {}))
    )
    sim = Simulation(
        parcels,
        channel,
        law=law,
        kernel=Gaussian(truncation=kernel_truncation),
        integrator=INTEGRATORS.create(integrator, courant=courant,
                                      **(integrator_options or {})),
        boundary=treatment,
        hydrodynamics=UniformCurrent((current, 0.0)),
        forces=ExternalForces(water_drag_coefficient=c_w),
        damping_time=damping_time,
        wall_standoff=wall_standoff,
    )
    if on_simulation is not None:
        on_simulation(sim)
    m0 = sim.total_mass()
    history: list[tuple[float, float, float]] = []
    outside_max = [0]
    stop_time = np.full(int(parcels.ids.max()) + 1, np.nan)  # when each parcel was stopped
    was_stopped = np.zeros(int(parcels.ids.max()) + 1, dtype=bool)
    releases = [0]

    def watch(s) -> bool:
        v = s.parcels.velocity
        vmax = float(np.hypot(v[:, 0], v[:, 1]).max())
        crit = s.parcels.critical
        extent = x_boom - float(s.parcels.position[crit, 0].min()) if crit.any() else 0.0
        history.append((s.time, vmax, extent, _bank_share(s), float(np.mean(crit))))
        ids = s.parcels.ids
        stopped = s.parcels.stopped
        releases[0] += int(np.sum(was_stopped[ids] & ~stopped))
        was_stopped[ids] = stopped
        new = stopped & np.isnan(stop_time[ids])
        stop_time[ids[new]] = s.time  # the first stop
        out = int(np.sum(~s.channel.contains(s.parcels.position)))
        outside_max[0] = max(outside_max[0], out)
        if progress is not None and s.step_count % 100 == 0:
            progress(
                f"{boundary}: step {s.step_count}, t = {s.time:.0f} s, max speed "
                f"{1000 * vmax:.2f} mm/s, outside {out}"
            )
        return s.time > 600.0 and vmax < rest_speed

    checkpoint = None if checkpoint is None else Path(checkpoint)
    prior = dict(cpu=0.0, wall=0.0)
    resumed_from = 0
    if checkpoint is not None and checkpoint.exists():
        with open(checkpoint, "rb") as fh:
            saved = pickle.load(fh)
        if saved.extra.get("fig4_run_key") != run_key:
            raise ValueError(
                f"checkpoint {checkpoint} was written by a run with other arguments "
                f"({saved.extra.get('fig4_run_key')}), not {run_key}; delete it or pass "
                "another checkpoint path")
        rec = saved.extra["fig4_records"]
        history[:] = rec["history"]
        stop_time[:] = rec["stop_time"]
        was_stopped[:] = rec["was_stopped"]
        releases[0], outside_max[0] = rec["releases"], rec["outside_max"]
        for name, value in rec["treatment"].items():
            setattr(treatment, name, value)
        prior.update(cpu=rec["cpu"], wall=rec["wall"])
        sim.state = saved
        resumed_from = sim.step_count
    cpu0, wall0 = time.process_time(), time.perf_counter()
    last_save = [cpu0]

    def save(s) -> None:
        snap = s.state.copy()
        snap.extra["fig4_run_key"] = run_key
        snap.extra["fig4_records"] = dict(
            history=list(history), stop_time=stop_time.copy(), was_stopped=was_stopped.copy(),
            releases=releases[0], outside_max=outside_max[0],
            treatment={name: getattr(treatment, name) for name in _TREATMENT_COUNTERS
                       if hasattr(treatment, name)},
            cpu=prior["cpu"] + time.process_time() - cpu0,
            wall=prior["wall"] + time.perf_counter() - wall0)
        atomic_write_bytes(checkpoint, pickle.dumps(snap))  # a kill keeps the previous one

    def watch_and_save(s) -> bool:
        done = watch(s)
        if checkpoint is not None and time.process_time() - last_save[0] >= checkpoint_every:
            save(s)
            last_save[0] = time.process_time()
        return done

    # Simulation honours the treatment's own step limit (the stiff repulsive wall)
    sim.run(t_max, observers=observers, stop_when=watch_and_save, max_steps=max_steps)
    if checkpoint is not None:
        save(sim)
    wall = prior["wall"] + time.perf_counter() - wall0
    cpu = prior["cpu"] + time.process_time() - cpu0
    p = sim.parcels
    vmax = float(np.hypot(p.velocity[:, 0], p.velocity[:, 1]).max())
    res = measure(
        p,
        x_boom=x_boom,
        width=width,
        parcel_size=parcel_size,
        current=current,
        c_w=c_w,
        t_io=t_io,
        concentration=concentration,
        max_concentration=max_concentration,
        friction_angle_deg=friction_angle_deg,
        bank_friction=bank_friction,
        fill=x_boom - fill_from,
        treatment=treatment,
        banks=channel.banks,
        lateral_stress_ratio=law.lateral_stress_ratio if stoppage == "pariset-hausser" else None,
    )
    res.update(force_balance(sim, res["x_head"], res["length_sim"], parcel_size))
    res.update(_toe_stop(p, stop_time, res, parcel_size, np.asarray(history)))
    res.update(_bank_share_summary(np.asarray(history), res["aspect_ratio"],
                                   friction_angle_deg, max_concentration))
    inside = channel.contains(p.position)
    res.update(
        boundary=boundary,
        releases=releases[0],
        at_rest=vmax < rest_speed,
        max_speed=vmax,
        sim_time=float(sim.time),
        steps=int(sim.step_count),
        rejected_steps=int(getattr(sim.state, "rejected_steps", 0)),
        bank_escapes=int(getattr(sim.state, "bank_escapes", 0)),
        wall_time=wall,
        cpu_time=cpu,
        resumed_from_step=resumed_from,
        mass_change=float(sim.total_mass() / m0 - 1.0),
        n_parcels=int(p.n),
        outside_at_end=int(np.sum(~inside)),
        outside_max=int(outside_max[0]),
        crossed=int(len(getattr(treatment, "crossed_ids", set()))),
        crossings=int(getattr(treatment, "crossings", 0)),
        guard_actions=int(getattr(treatment, "guard_actions", 0)),
        guarded=int(len(getattr(treatment, "guarded_ids", set()))),
        history=np.asarray(history),
    )
    return res


def force_balance(sim, x_head: float, length: float, parcel_size: float) -> dict:
    """Static force balance of the final state, relative to the drag on a parcel at rest.

    Evaluates the forces once more at the final positions and velocities (on a
    copy of the state: the Fig. 3 case's ``final_state_accelerations``):
    ``a = a_internal + a_other + a_drag(V)`` (eqs. 20-21, 31-32). A parcel in
    contact with a wall may also take bank friction (eq. 40) along the wall up
    to its capacity ``F_N tan(phi_B)`` (the static friction of the stick-slip
    solve), so the tangential part of its ``a`` is cancelled within that
    capacity. The residual ``|a|`` is divided by ``|a_drag(0)|``, the load a
    parcel of the jam carries. Near 0 means the jam is held by its stresses and
    its banks; a held parcel (stopped by eq. 50) with a large residual is held
    by the stoppage. Returns (dimensionless unless stated) the rms over the jam
    body (as for the L2 error), over its wall contacts and over its other
    (interior) parcels, the largest over the body, the share of the total drag
    on the body that its forces do not balance (``unbalanced_drag_share``: the
    part the stoppage holds), and the bank friction this balance needs over its
    capacity (``friction_needed``).
    """
    from verification.fig3_static_jam import final_state_accelerations

    prob, a, load = final_state_accelerations(sim)
    p = prob.parcels
    contact = np.zeros(p.n, dtype=bool)
    needed = capacity = 0.0
    if prob.wall_contacts is not None:
        parcel, tangent, cap = prob.wall_contacts
        for k, t, c in zip(parcel, tangent, cap, strict=True):
            at = float(a[k] @ t)
            use = float(np.clip(at, -c / p.mass[k], c / p.mass[k]))
            a[k] -= use * t
            contact[k] = True
            needed += abs(use) * p.mass[k]
            capacity += c
    rel = np.hypot(a[:, 0], a[:, 1]) / load
    xj = p.position[:, 0] - x_head
    body = (xj >= parcel_size) & (xj <= length - parcel_size)
    force = np.hypot(a[:, 0], a[:, 1]) * p.mass
    drag = load * p.mass

    def rms(mask):
        return float(np.sqrt(np.mean(rel[mask] ** 2))) if mask.any() else float("nan")

    return dict(
        residual_rms=rms(body),
        residual_contacts_rms=rms(body & contact),
        residual_interior_rms=rms(body & ~contact),
        residual_max_body=float(rel[body].max()) if body.any() else float("nan"),
        unbalanced_drag_share=float(force[body].sum() / drag[body].sum())
        if body.any() else float("nan"),
        friction_needed=float(needed / capacity) if capacity > 0 else float("nan"),
    )


def _toe_stop(p, stop_time, res, parcel_size, history) -> dict:
    """When the parcels of the downstream fifth of the jam were stopped, and how long the
    jam (the extent of the critical parcels from the boom) was then, s and m."""
    xj = p.position[:, 0] - res["x_head"]
    toe = xj > 0.8 * res["length_sim"]
    t_stop = stop_time[p.ids[toe]]
    if not np.isfinite(t_stop).any() or history.size == 0:
        return dict(toe_stop_time=float("nan"), length_at_toe_stop=float("nan"))
    t_med = float(np.nanmedian(t_stop))
    k = int(np.argmin(np.abs(history[:, 0] - t_med)))
    return dict(toe_stop_time=t_med, length_at_toe_stop=float(history[k, 2]))


def _bank_share(sim) -> float:
    """Share of the water drag on the ice that the bank friction carries in the last step.

    ``-sum(F_f,x) / sum(D_x)`` over all parcels: the x-components of the stick-slip
    friction the implicit step applied at the wall contacts (N) and of the drag of
    eqs. 31-32 at the current velocities (N); 0 when no parcel touches a wall. NaN for
    a treatment without stick-slip contacts or with no drag, and for a step after which
    parcels left the channel (the step's arrays no longer match the parcels: fixed
    particles can let ice through the boom). Dimensionless.
    """
    prob = getattr(sim, "last_problem", None)
    if prob is None or prob.water_velocity.shape[0] != sim.parcels.n:
        return float("nan")
    friction = getattr(prob, "wall_friction", None)
    if friction is None:  # stick-slip on but no parcel at a wall: no bank friction
        if not (sim.integrator.solves_wall_friction
                and getattr(sim.boundary, "stick_slip", False)):
            return float("nan")
        friction = np.zeros((sim.parcels.n, 2))
    p = sim.parcels
    drag = float(np.sum(p.mass * prob.drag_acceleration(p.velocity)[:, 0]))
    return float(-np.sum(friction[:, 0]) / drag) if drag > 0 else float("nan")


def eq48_bank_share(mu: float, aspect_ratio: float) -> float:
    """Share of the drag on a jam of ``L / B = aspect_ratio`` that eq. 48's banks carry.

    From eq. 48's width-averaged balance ``dF/dx = tau - (2 mu / B) F`` with F = 0 at the
    head, the boom takes ``F(L) = (tau B / 2 mu)(1 - exp(-2 mu L / B))`` of the drag
    ``tau L`` (per unit width), so the banks take ``1 - (1 - exp(-a)) / a``, a = 2 mu L / B.
    Dimensionless.
    """
    a = 2.0 * mu * aspect_ratio
    if a <= 0:
        return 0.0
    return float(1.0 + math.expm1(-a) / a)


def mu_from_bank_share(share: float, aspect_ratio: float) -> float:
    """The bank coefficient mu whose eq. 48 balance gives ``share`` (inverse of
    :func:`eq48_bank_share`); NaN if there is none in (0, 20]."""
    from scipy.optimize import brentq

    if not (np.isfinite(share) and 0.0 < share < eq48_bank_share(20.0, aspect_ratio)):
        return float("nan")
    return float(brentq(lambda m: eq48_bank_share(m, aspect_ratio) - share, 1e-9, 20.0))


def _bank_share_summary(history, aspect_ratio, friction_angle_deg, concentration) -> dict:
    """The bank friction's share of the drag while the jam formed and at the end.

    While forming: the median over the steps at which 25-90 % of the parcels were critical
    (the jam in contact with the boom and still creeping; before that the ice is still
    decelerating, after it the held parcels take the load). Compared with eq. 48's share
    for the final L/B at mu_1 (:func:`eq48_bank_share`), and expressed as the mu that
    would give it (:func:`mu_from_bank_share`). Dimensionless.
    """
    mu1, _ = analytic.pariset_hausser_coefficients(friction_angle_deg, concentration)
    out = dict(bank_share_forming=float("nan"), bank_share_end=float("nan"),
               bank_share_eq48=eq48_bank_share(mu1, aspect_ratio),
               mu_from_share_forming=float("nan"), mu_from_share_end=float("nan"))
    if not len(history):
        return out
    share, crit = history[:, 3], history[:, 4]
    forming = (crit >= 0.25) & (crit <= 0.9) & np.isfinite(share)
    if forming.any():
        out["bank_share_forming"] = float(np.median(share[forming]))
    out["bank_share_end"] = float(share[-1])
    out["mu_from_share_forming"] = mu_from_bank_share(out["bank_share_forming"], aspect_ratio)
    out["mu_from_share_end"] = mu_from_bank_share(out["bank_share_end"], aspect_ratio)
    return out


def measure(
    p,
    *,
    x_boom,
    width,
    parcel_size,
    current,
    c_w,
    t_io,
    concentration,
    max_concentration,
    friction_angle_deg,
    bank_friction,
    fill,
    treatment=None,
    banks=(),
    lateral_stress_ratio=None,
) -> dict:
    """Compare a jam at rest (parcels ``p``) with eqs. 48-49; numbers in SI units.

    Besides the errors against eq. 48 as printed: against eq. 48 started from
    ``t = t_io`` at the head (``l2_vs_eq48_from_t_io``), and, when the rest
    state's lateral stress ratio K is given, against the eq. 48 form for a bank
    coefficient ``mu = tan(phi_B) K`` (``l2_vs_designed``: the width-averaged
    Coulomb balance the SPH jam is built to satisfy; equal to eq. 48 when
    ``tan(phi_B) K = mu_1``).
    """
    n_across = max(1, int(round(width / parcel_size)))
    inside = (p.position[:, 1] > 0) & (p.position[:, 1] < width) & (p.position[:, 0] < x_boom)
    order = np.argsort(np.where(inside, p.position[:, 0], np.inf))
    x_sorted = p.position[order, 0]
    row1 = x_sorted[:n_across].mean()
    row2 = x_sorted[n_across : 2 * n_across].mean()
    x_head = row1 - 0.5 * (row2 - row1)
    length_sim = x_boom - x_head
    ice_per_width = concentration * t_io * fill
    eq = dict(
        width=width,
        v_water=current,
        c_w=c_w,
        concentration=max_concentration,
        friction_angle_deg=friction_angle_deg,
    )
    length_th, toe_th = analytic.jam_length_eq48(ice_per_width, **eq)
    t_eq = analytic.equilibrium_thickness_eq49(**eq)
    xj = p.position[:, 0] - x_head
    t_th = analytic.jam_thickness_eq48(np.clip(xj, 0, None), **eq)
    body = inside & (xj >= parcel_size) & (xj <= length_sim - parcel_size)
    err = p.thickness[body] - t_th[body]
    l2 = float(np.sqrt(np.sum(err**2) / np.sum(t_th[body] ** 2)))
    linf = float(np.max(np.abs(err)) / np.max(t_th[body]))
    # thickness reached just upstream of the boom: the second row from the boom
    valid = np.flatnonzero(inside)
    by_x = valid[np.argsort(p.position[valid, 0])]
    near = by_x[-2 * n_across : -n_across] if by_x.size >= 2 * n_across else by_x
    t_near = float(p.thickness[near].mean())
    xj_near = float(xj[near].mean())
    t_th_near = float(analytic.jam_thickness_eq48(max(xj_near, 0.0), **eq))
    # width-averaged profile
    edges = np.arange(x_head, x_boom + parcel_size / 2, parcel_size / 2)
    k = np.digitize(p.position[inside, 0], edges)
    centres, means = [], []
    for b in np.unique(k):
        sel = k == b
        centres.append(float(np.mean(xj[inside][sel])))
        means.append(float(np.mean(p.thickness[inside][sel])))
    # the SPH's own bank stress ratio and the prediction it implies
    k_ratio, t_eq_sph, mu1_sph = _sph_consistent(
        p, body, width, parcel_size, current, c_w, friction_angle_deg, bank_friction
    )
    out = dict(
        l2=l2,
        linf=linf,
        x_head=float(x_head),
        x_boom=float(x_boom),
        length_sim=float(length_sim),
        aspect_ratio=float(length_sim / width),
        length_theory=float(length_th),
        length_error=float(length_sim / length_th - 1.0),
        t_eq=float(t_eq),
        toe_theory=float(toe_th),
        t_near_boom=t_near,
        t_theory_near_boom=t_th_near,
        near_boom_error=float(t_near / t_th_near - 1.0),
        fraction_of_t_eq=float(t_near / t_eq),
        profile_x=np.asarray(centres),
        profile_t=np.asarray(means),
        x=p.position[:, 0].copy(),
        y=p.position[:, 1].copy(),
        vx=p.velocity[:, 0].copy(),
        vy=p.velocity[:, 1].copy(),
        stopped=p.stopped.copy(),
        thickness=p.thickness.copy(),
        bank_stress_ratio=k_ratio,
        t_eq_sph_consistent=t_eq_sph,
        mu1_sph_consistent=mu1_sph,
    )
    out.update(_bank_forces(treatment, p, banks, length_sim))
    t_h = analytic.jam_thickness_eq48(np.clip(xj, 0, None), head_thickness=t_io, **eq)
    out["l2_vs_eq48_from_t_io"] = _rel_l2(p.thickness[body], t_h[body])
    out["strength_at_critical"] = _strength_at_critical(p, body)
    out["mu_fit"], out["l2_vs_fit"] = _fit_mu(
        xj[body], p.thickness[body], width, current, c_w, friction_angle_deg, t_io
    )
    out["designed_mu"] = float("nan")
    out["l2_vs_designed"] = float("nan")
    if lateral_stress_ratio is not None:
        mu = bank_friction * lateral_stress_ratio
        t_d = _eq48_form(np.clip(xj, 0, None), mu, width, current, c_w, friction_angle_deg, t_io)
        out["designed_mu"] = float(mu)
        out["l2_vs_designed"] = _rel_l2(p.thickness[body], t_d[body])
    # diagnostics: the frictionless theory (eq. 47) on the same body, and how much of the
    # Coulomb capacity tan(phi_B) F_N the bank friction uses at rest
    t47 = analytic.jam_thickness_eq47(
        np.clip(xj, 0, None),
        t_io=t_io,
        v_water=current,
        c_w=c_w,
        friction_angle_deg=friction_angle_deg,
    )
    out["l2_vs_eq47"] = float(
        np.sqrt(np.sum((p.thickness[body] - t47[body]) ** 2) / np.sum(t47[body] ** 2))
    )
    cap = bank_friction * out["bank_normal_force_per_length"]
    out["friction_mobilised"] = (
        float(out["bank_friction_per_length"] / cap) if cap > 0 else float("nan")
    )
    # L2 of the SPH against the SPH-consistent prediction (diagnostic)
    if np.isfinite(t_eq_sph):
        t_c = np.sqrt(
            np.maximum(
                t_io**2, t_eq_sph**2 * -np.expm1(-2 * mu1_sph * np.clip(xj, 0, None) / width)
            )
        )
        out["l2_vs_sph_consistent"] = float(
            np.sqrt(np.sum((p.thickness[body] - t_c[body]) ** 2) / np.sum(t_c[body] ** 2))
        )
    else:
        out["l2_vs_sph_consistent"] = float("nan")
    return out


def _strength_at_critical(p, body: np.ndarray) -> float:
    """How much of its strength a critical body parcel had when it turned critical.

    The thickness-weighted mean of ``P_c / P`` (eq. 50's stored strength over the
    current one) over the critical parcels of the jam body; with eq. 7 at N = N_max,
    ``P`` is proportional to t, so this is the share of the final thickness reached
    before the parcel turned critical (1: its thickness was built while it followed
    the plain viscous-plastic law, not in the rest state). NaN if no body parcel is
    critical. Dimensionless.
    """
    crit = body & p.critical & (p.pressure > 0)
    if not crit.any():
        return float("nan")
    ratio = p.pressure_c[crit] / p.pressure[crit]
    w = p.thickness[crit]
    return float(np.sum(ratio * w) / np.sum(w))


def _rel_l2(value: np.ndarray, reference: np.ndarray) -> float:
    return float(np.sqrt(np.sum((value - reference) ** 2) / np.sum(reference**2)))


def _eq48_form(xj, mu, width, current, c_w, friction_angle_deg, t_io=0.0) -> np.ndarray:
    """Eq. 48's width-averaged balance for a bank coefficient ``mu``, m.

    ``d(C t^2)/dx = rho C_w V^2 - (2 mu / B) C t^2`` with eq. 47's
    ``C = K_p (1 - rho_i/rho) rho_i g / 2``, from ``t = t_io`` at the head:
    ``t_eq^2 = B rho C_w V^2 / (2 mu C)``; with ``mu = mu_1`` this is eq. 48-49
    (eq. 49's t_eq, identically).
    """
    phi = math.radians(friction_angle_deg)
    kp = math.tan(math.pi / 4 + phi / 2) ** 2
    c = kp * (1 - RHO_ICE / RHO_WATER) * RHO_ICE * GRAVITY / 2
    t_eq2 = width * RHO_WATER * c_w * current**2 / (2 * mu * c)
    return np.sqrt(t_eq2 - (t_eq2 - t_io**2) * np.exp(-2 * mu * np.asarray(xj) / width))


def _fit_mu(xj, thickness, width, current, c_w, friction_angle_deg, t_io) -> tuple:
    """Bank coefficient mu whose eq. 48 form (from t_io) fits the jam best, and its L2."""
    if thickness.size == 0:
        return float("nan"), float("nan")
    mus = np.linspace(0.02, 2.0, 199)
    errs = [
        _rel_l2(thickness, _eq48_form(xj, mu, width, current, c_w, friction_angle_deg, t_io))
        for mu in mus
    ]
    k = int(np.argmin(errs))
    return float(mus[k]), float(errs[k])


def _sph_consistent(
    p, body, width, parcel_size, current, c_w, friction_angle_deg, bank_friction
) -> tuple[float, float, float]:
    """k = sigma_yy / sigma_xx of the body parcels on the banks; t_eq and mu_1 it implies."""
    bank = body & ((p.position[:, 1] < parcel_size) | (p.position[:, 1] > width - parcel_size))
    if not bank.any() or not np.any(p.sxx[bank] < 0):
        return float("nan"), float("nan"), float("nan")
    k = float(np.sum(p.syy[bank]) / np.sum(p.sxx[bank]))
    phi = math.radians(friction_angle_deg)
    kp = math.tan(math.pi / 4 + phi / 2) ** 2
    s = RHO_ICE / RHO_WATER
    c = kp * (1 - s) * RHO_ICE * GRAVITY / 2
    mu1 = bank_friction * k
    if mu1 <= 0:
        return k, float("nan"), float("nan")
    t_eq = math.sqrt(width * RHO_WATER * c_w * current**2 / (2 * c * mu1))
    return k, t_eq, mu1


def _bank_forces(treatment, p, banks, length_sim) -> dict:
    """Normal bank force and bank friction per unit length of ice-covered bank, N/m."""
    out = dict(bank_normal_force_per_length=float("nan"), bank_friction_per_length=float("nan"))
    if treatment is None or not getattr(treatment, "last_wall_normal_force", None):
        return out
    per_wall = treatment.last_wall_normal_force
    if len(per_wall) < len(banks) or len(per_wall[0]) != p.n:
        return out
    normal = sum(float(np.sum(per_wall[k])) for k in range(len(banks)))
    bank_len = len(banks) * max(length_sim, 1e-9)
    fric = treatment.last_friction
    near_bank = np.zeros(p.n, dtype=bool)
    for k in range(len(banks)):
        near_bank |= per_wall[k] > 0
    friction = float(np.sum(np.abs(fric[near_bank, 0]))) if len(fric) == p.n else float("nan")
    out["bank_normal_force_per_length"] = normal / bank_len
    out["bank_friction_per_length"] = friction / bank_len
    return out


def plot_profiles(path: Path, runs: dict, title: str) -> Path:
    """Width-averaged thickness profiles of ``runs`` against eqs. 48-49 (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    ref = None
    for name, r in runs.items():
        rest = "" if r.get("at_rest") else ", not at rest"
        ax.plot(
            r["profile_x"],
            r["profile_t"],
            "o-",
            ms=3,
            label=f"SPH, {name} (L = {r['length_sim']:.0f} m, L2 = {100 * r['l2']:.1f} %{rest})",
        )
        ref = ref or r
    xs = np.linspace(0, max(ref["length_theory"], ref["length_sim"]), 300)
    p = ref["params"]
    eq = dict(
        width=p["width"],
        v_water=p["current"],
        c_w=p["c_w"],
        concentration=p["max_concentration"],
        friction_angle_deg=p["friction_angle_deg"],
    )
    ax.plot(
        xs,
        analytic.jam_thickness_eq48(xs, **eq),
        "k-",
        lw=2,
        label=f"eqs. 48-49 (L = {ref['length_theory']:.0f} m)",
    )
    ax.axhline(ref["t_eq"], color="k", ls=":", lw=1, label=f"t_eq (eq. 49) = {ref['t_eq']:.2f} m")
    l47, _ = analytic.jam_length_eq47(
        p["concentration"] * p["t_io"] * (p["length"] - p["boom_from_end"]),
        t_io=p["t_io"],
        v_water=p["current"],
        c_w=p["c_w"],
        max_concentration=p["max_concentration"],
        friction_angle_deg=p["friction_angle_deg"],
    )
    x47 = np.linspace(0, l47, 200)
    ax.plot(
        x47,
        analytic.jam_thickness_eq47(
            x47,
            t_io=p["t_io"],
            v_water=p["current"],
            c_w=p["c_w"],
            friction_angle_deg=p["friction_angle_deg"],
        ),
        color="0.5",
        ls="-.",
        lw=1.5,
        label=f"eq. 47, no bank friction (L = {l47:.0f} m)",
    )
    if np.isfinite(ref["t_eq_sph_consistent"]):
        t_c = np.sqrt(
            np.maximum(
                p["t_io"] ** 2,
                ref["t_eq_sph_consistent"] ** 2
                * -np.expm1(-2 * ref["mu1_sph_consistent"] * xs / p["width"]),
            )
        )
        ax.plot(
            xs,
            t_c,
            "k--",
            lw=1,
            label=f"eq. 48 form with the SPH bank stress (k = {ref['bank_stress_ratio']:.2f})",
        )
    ax.set(
        xlabel="distance from jam head x_j (m)", ylabel="width-averaged thickness (m)",
        title="\n".join(textwrap.wrap(title, 85)),  # a long title on two lines, not clipped
    )
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _note(name: str, r: dict) -> str:
    return (
        f"{name}: n = {r['n_parcels']}, L = {r['length_sim']:.1f} m = "
        f"{r.get('aspect_ratio', float('nan')):.2f} channel widths (eqs. 48-49: "
        f"{r['length_theory']:.1f} m, {100 * r['length_error']:+.1f} %), L2 = "
        f"{100 * r['l2']:.2f} %, Linf = {100 * r['linf']:.2f} %, near boom "
        f"{r['t_near_boom']:.3f} m vs eq. 48 {r['t_theory_near_boom']:.3f} m "
        f"({100 * r['near_boom_error']:+.1f} %; {100 * r['fraction_of_t_eq']:.0f} % of t_eq = "
        f"{r['t_eq']:.3f} m), L2 against eq. 48 from t_io at the head "
        f"{100 * r.get('l2_vs_eq48_from_t_io', float('nan')):.1f} %, against the eq. 48 form "
        f"with mu = tan(phi_B) K = {r.get('designed_mu', float('nan')):.3f}: "
        f"{100 * r.get('l2_vs_designed', float('nan')):.1f} %, best-fitting eq. 48 form: mu = "
        f"{r.get('mu_fit', float('nan')):.2f} (L2 {100 * r.get('l2_vs_fit', float('nan')):.1f} "
        f"%), bank stress ratio k = "
        f"sigma_yy/sigma_xx = "
        f"{r['bank_stress_ratio']:.3f} -> SPH-consistent t_eq {r['t_eq_sph_consistent']:.3f} m, "
        f"L2 against that form {100 * r['l2_vs_sph_consistent']:.1f} %; L2 against the "
        f"frictionless eq. 47 {100 * r.get('l2_vs_eq47', float('nan')):.1f} %; bank normal force "
        f"{r['bank_normal_force_per_length']:.1f} N/m, bank friction "
        f"{r['bank_friction_per_length']:.1f} N/m ("
        f"{100 * r.get('friction_mobilised', float('nan')):.1f} % of tan(phi_B) F_N); "
        f"force balance at the end (residual over the drag load, bank friction within its "
        f"capacity): rms {r.get('residual_rms', float('nan')):.3f} over the body (wall "
        f"contacts {r.get('residual_contacts_rms', float('nan')):.3f}, interior "
        f"{r.get('residual_interior_rms', float('nan')):.3f}), largest "
        f"{r.get('residual_max_body', float('nan')):.3f}, drag not balanced (held by the "
        f"stoppage) {100 * r.get('unbalanced_drag_share', float('nan')):.0f} %, bank friction "
        f"needed {100 * r.get('friction_needed', float('nan')):.0f} % of its capacity; "
        f"bank friction's share of the drag while forming "
        f"{r.get('bank_share_forming', float('nan')):.2f} (mu "
        f"{r.get('mu_from_share_forming', float('nan')):.2f}), at the end "
        f"{r.get('bank_share_end', float('nan')):.2f} (mu "
        f"{r.get('mu_from_share_end', float('nan')):.2f}), eq. 48's "
        f"{r.get('bank_share_eq48', float('nan')):.2f}; "
        f"strength at turning critical P_c/P "
        f"{r.get('strength_at_critical', float('nan')):.3f}; toe "
        f"(downstream fifth) stopped at t = {r.get('toe_stop_time', float('nan')):.0f} s with the "
        f"jam {r.get('length_at_toe_stop', float('nan')):.0f} m long; "
        f"at rest: {r['at_rest']} (max speed "
        f"{1000 * r['max_speed']:.2f} mm/s at t = {r['sim_time']:.0f} s, {r['steps']} steps, "
        f"{r['wall_time']:.0f} s wall; {r.get('releases', 0)} releases of stopped parcels); "
        f"crossings {r['crossings']} ({r['crossed']} parcels), "
        f"guard actions {r['guard_actions']}, outside at end {r['outside_at_end']}"
    )


CASE_METHOD = dict(kernel_truncation=3.0, courant=0.3, damping_time=20.0)
"""The Fig. 3 case's numerical choices, which the case (:func:`run`) adds to every run: the
Gaussian in a 6l x 6l window (pitfall 7: with the paper's 4l x 4l window a force jump of
~1e-3 m/s^2 where a neighbour crosses the window edge keeps a clumped pair of boom parcels
in a relay cycle at 1.5-3.6 mm/s, measured on the quick geometry), the Courant number 0.3
(eq. 35 advances positions with the mean of the two half-step velocities, which amplifies an
undamped oscillation of frequency omega by (1 + (omega dt)^2 / 2)^(1/2) per step: 22 % at
omega dt = 1, 2 % at 0.3) and zig-zag damping tau = 20 s. :func:`simulate_bank_jam`'s own
defaults (the paper's window, Courant 1.0, tau = 60 s) are kept for the method comparison
(verification/compare_boundaries.py) and the cheap test of the mechanism."""

QUICK = dict(
    PAPER, length=1400.0, width=150.0, boom_from_end=100.0, fill_from=100.0, parcel_size=25.0,
    t_max=16000.0,
)
"""The quick configuration: the paper's parameters on a 150 m wide channel (288 parcels of
25 m filling 1200 m up to the boom), until at rest or 16000 s (the jam is still forming at
4000 s: parcels at its head at 5 cm/s; with :data:`CASE_METHOD` it came to rest at 6802 s,
measured 2026-12-22; at 5784-7875 s over runs that differ by round-off only)."""

QUICK_OTHER = dict(
    OTHER, length=1400.0, width=150.0, boom_from_end=100.0, fill_from=100.0, parcel_size=25.0,
    t_max=16000.0,
)
"""The non-paper set (V 0.8 m/s, phi 40 deg, tan(phi_B) = tan 40 deg) on the quick geometry."""

MECHANISM_K = 0.15
"""Lateral stress ratio of the mechanism check (half Pariset & Hausser's 1 - sin phi, so
that the bank's Coulomb capacity, not the ice's shear strength, is the weaker limit)."""


CASE_THRESHOLDS = dict(stop_speed=5e-4, rest_speed=5e-4, delta_min=1e-7,
                       critical_speed=1e-3, critical_strain_rate=1e-4)
"""The case's dimensional thresholds of the rest state (m/s and 1/s): the paper's stop
speed 0.5 mm/s and critical stoppage (speed 1 mm/s, delta_c 1e-4 1/s, eq. 50), the law's
Delta_min and the run's rest criterion."""


def thresholds_times(factor: float) -> dict:
    """:func:`simulate_bank_jam` arguments with every rest-state threshold of
    :data:`CASE_THRESHOLDS` times ``factor`` and the zig-zag damping time of
    :data:`CASE_METHOD` divided by it (SI units; five significant digits)."""
    def times(value: float, power: int = 1) -> float:
        return float(f"{value * factor**power:.5g}")

    law = ("critical_speed", "critical_strain_rate")
    return dict(
        {k: times(v) for k, v in CASE_THRESHOLDS.items() if k not in law},
        damping_time=times(CASE_METHOD["damping_time"], -1),
        law_options={k: times(CASE_THRESHOLDS[k]) for k in law},
    )


THRESHOLD_CHECK = 0.5
"""Factor of the threshold check: the quick paper set with every rest-state threshold
halved (:func:`thresholds_times`). The answer must not hang on these numerical
thresholds; the aspect-ratio study found that it does (docs/verification.rst)."""


FULL_T_MAX = 18 * 3600.0
"""The full mode's limit for the paper set, s. With :data:`CASE_METHOD` and the stopped
wall parcels held across the banks the paper-size jam came to rest at t = 51570 s (14.3 h,
9171 steps, about 8600 s of CPU time; measured 2026-12-17), its last parcels creeping
through the held jam at 0.5-1.2 mm/s from 8 h on; 6 h, the limit before, ended it
while it still moved. Rerun 2026-12-22 with the faster stick-slip solve (round-off apart,
the same method): at rest at 40718 s (11.3 h, 7223 steps, 1871 s wall), the whole full
mode in 3188 s wall."""


def _long_run(out_dir: Path, name: str) -> dict:
    """Checkpoint (``out_dir/fig4_NAME.pkl``) and stderr progress for a full-mode run."""
    out_dir.mkdir(parents=True, exist_ok=True)
    return dict(
        checkpoint=out_dir / f"fig4_{name}.pkl",
        progress=lambda line: print(f"[fig4 {name}] {line}", file=sys.stderr, flush=True),
    )


def run(out_dir: Path, quick: bool = False) -> CaseResult:
    """The verification case for ``riverice verify``.

    Full: the paper's set (:data:`PAPER`, to rest or :data:`FULL_T_MAX`) and the
    non-paper set (:data:`OTHER`, 3 h), each checkpointed in ``out_dir``
    (``fig4_paper.pkl``, ``fig4_other.pkl``: an interrupted run continues where it
    stopped when the case is run again into the same folder; a finished one is measured
    again at once, so delete them for a fresh run, e.g. after a change of the code) and
    with a line of progress on stderr every 100 steps. Quick: both on the 150 m geometry
    (:data:`QUICK`, :data:`QUICK_OTHER`). Every run uses :data:`CASE_METHOD`. Both modes
    add the mechanism check on the quick geometry: the rest state's lateral stress ratio
    K = :data:`MECHANISM_K` instead of 1 - sin phi, measured against the eq. 48 form
    with ``mu = tan(phi_B) K``, and the threshold check on the quick geometry: the paper
    set with every rest-state threshold times :data:`THRESHOLD_CHECK`
    (:func:`thresholds_times`), against the same eq. 48 target.
    """
    out_dir = Path(out_dir)
    main_cfg = dict(QUICK if quick else dict(PAPER, t_max=FULL_T_MAX), **CASE_METHOD)
    other_cfg = dict(QUICK_OTHER if quick else dict(OTHER, t_max=3 * 3600.0), **CASE_METHOD)
    main = simulate_bank_jam(**main_cfg, **({} if quick else _long_run(out_dir, "paper")))
    main["params"] = main_cfg
    alt = simulate_bank_jam(**other_cfg, **({} if quick else _long_run(out_dir, "other")))
    alt["params"] = other_cfg
    mech_cfg = dict(QUICK, lateral_stress_ratio=MECHANISM_K, **CASE_METHOD)
    mech = simulate_bank_jam(**mech_cfg)
    mech["params"] = mech_cfg
    thr_cfg = dict(QUICK, **CASE_METHOD)
    thr_cfg.update(thresholds_times(THRESHOLD_CHECK))
    thr = simulate_bank_jam(**thr_cfg)
    thr["params"] = thr_cfg
    return evaluate(out_dir, main, alt, mech, quick=quick, threshold=thr)


def evaluate(
    out_dir: Path, main: dict, alt: dict, mech: dict | None = None, quick: bool = False,
    threshold: dict | None = None,
) -> CaseResult:
    """Figures, metrics and notes from the runs: paper set ``main``, other set ``alt``, the
    mechanism check ``mech`` (K = :data:`MECHANISM_K`) and the threshold check
    ``threshold`` (thresholds x :data:`THRESHOLD_CHECK`)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    def label(r):
        q = r["params"]
        return (
            f"B = {q['width']:g} m, V = {q['current']:g} m/s, phi = {q['friction_angle_deg']:g} "
            f"deg, tan phi_B = {q['bank_friction']:g}"
        )

    figs = [
        plot_profiles(
            out_dir / "fig4_bank_friction.png",
            {"images": main},
            f"Static jam with bank friction (Fig. 4{', quick' if quick else ''}): {label(main)}",
        ),
        plot_profiles(
            out_dir / "fig4_other_set.png",
            {"images": alt},
            f"Static jam with bank friction: {label(alt)}",
        ),
    ]
    if mech is not None:
        figs.append(
            plot_profiles(
                out_dir / "fig4_mechanism.png",
                {f"K = {MECHANISM_K:g}": mech},
                f"Mechanism check, lateral stress ratio K = {MECHANISM_K:g}: {label(mech)}",
            )
        )
    metrics = [
        Metric(
            "relative L2 error of thickness over the jam body vs eq. 48",
            main["l2"],
            0.05,
            "issue 4 target",
        ),
        Metric(
            "relative L-infinity error over the body vs eq. 48",
            main["linf"],
            0.15,
            "local error near head/toe of an SPH profile with l = parcel size (as Fig. 3)",
        ),
        Metric(
            "thickness near the boom vs eq. 48 there |t/t_48 - 1|",
            abs(main["near_boom_error"]),
            0.05,
            "issue 4: t_eq reached upstream of the boom",
        ),
        Metric(
            "jam length error |L/L_48 - 1|",
            abs(main["length_error"]),
            0.05,
            "same target as Fig. 3",
        ),
        Metric(
            "largest parcel speed at the end (rest criterion)",
            main["max_speed"],
            5e-4,
            "issue 4: compare once the ice is at rest (the stop speed 0.5 mm/s of section 4, "
            "before t_max)",
            unit="m/s",
        ),
        Metric(
            "parcels outside the banks at the end",
            main["outside_at_end"],
            0,
            "the method of images with its guard must keep every parcel inside",
            unit="1",
        ),
        Metric(
            "relative mass change",
            abs(main["mass_change"]),
            1e-12,
            "parcel masses are constant; only round-off",
        ),
        Metric(
            f"other set ({label(alt)}): L2 vs eq. 48",
            alt["l2"],
            0.05,
            "same target for other parameters",
        ),
        Metric(
            "other set: jam length error",
            abs(alt["length_error"]),
            0.05,
            "same target for other parameters",
        ),
        Metric(
            "other set: largest parcel speed at the end",
            alt["max_speed"],
            5e-4,
            "same rest criterion",
            unit="m/s",
        ),
    ]
    runs = [("paper set", main), ("other set", alt)]
    if mech is not None:
        metrics += [
            Metric(
                f"mechanism check (K = {MECHANISM_K:g}): L2 vs the eq. 48 form with "
                "mu = tan(phi_B) K",
                mech["l2_vs_designed"],
                0.05,
                "with the bank's Coulomb capacity tan(phi_B) K below the ice's own shear "
                "strength, the jam follows the eq. 48 balance for that capacity",
            ),
        ]
        runs.append(("mechanism check", mech))
    if threshold is not None:
        tag = f"thresholds x {THRESHOLD_CHECK:g}"
        figs.append(
            plot_profiles(
                out_dir / "fig4_threshold_check.png",
                {tag: threshold},
                f"Threshold check, every rest-state threshold x {THRESHOLD_CHECK:g} (damping "
                f"time x {1 / THRESHOLD_CHECK:g}): {label(threshold)}",
            )
        )
        metrics.append(
            Metric(
                f"threshold check (quick paper set, every rest-state threshold x "
                f"{THRESHOLD_CHECK:g}): L2 vs eq. 48",
                threshold["l2"],
                0.05,
                "the answer must not hang on the stoppage's numerical thresholds (the "
                "critical speed and delta_c of eq. 50, the stop and rest speeds, Delta_min, "
                "the damping time): with half of them the same target",
            )
        )
        runs.append(("threshold check", threshold))
    notes = [f"configuration: {'QUICK' if quick else 'PAPER'}"] + [_note(n, r) for n, r in runs]
    data = {name: {k: v for k, v in r.items() if np.isscalar(v)} for name, r in runs}
    result = CaseResult(metrics=metrics, figures=figs, notes=notes, data=data)
    return result


CASE = Case(
    name="fig4_bank_friction",
    description="Static jam at a boom with bank friction (Fig. 4, section 4, eq. 40) against "
    "eqs. 48-49 (Pariset & Hausser): width-averaged thickness profile, L2/Linf over "
    "the jam body, thickness reached near the boom and t_eq, jam length, crossings; "
    "a non-paper set (V 0.8 m/s, phi 40 deg; B 150 m in quick mode, 300 m in full).",
    function=run,
    expected_failure=True,
    xfail_reason=(
        "measured 2026-12-22 with CASE_METHOD (6l x 6l window, Courant 0.3, tau 20 s), "
        "the stopped wall parcels held normal to the bank (hold_stopped_at_walls) and the "
        "stick-slip solve through the Schur complement, quick geometry (B = 150 m, 288 "
        "parcels), each run to rest: paper set at rest at 6802 s, L2 4.3 % vs eq. 48, "
        "Linf 9.0 %, length -4.2 %, near the boom -1.1 % (within every target, but by "
        "less than round-off moves it: L2 3.9-5.1 % over 14 runs that differ only by "
        "round-off, verification/fig4_roundoff.py); other set (V 0.8 m/s, phi 40 deg) at "
        "rest at 5443 s, L2 6.0 %, length -7.0 %, near the boom +2.9 % (target 5 %: the "
        "jam is short and thick, 1.78 channel widths, best-fitting eq. 48 form mu = 0.23 "
        "against 0.30); mechanism check K = 0.15: L2 6.9 % vs the eq. 48 form for mu = "
        "tan(phi_B) K (target 5 %; at rest at 8820 s; best fit mu 0.23); threshold check "
        "(the quick paper set with every rest-state threshold x 0.5, the damping time x "
        "2): at rest at 7939 s, L2 7.5 %, length -7.4 %, near the boom +6.8 %, best fit "
        "mu 0.22 (target 5 %; 6.1 % in the run of 2026-12-18, which differed by round-off). "
        "On a new host of the same kind (2026-12-24, the same code) the paper set gave the "
        "same numbers to 1e-10, and the others differed by round-off: other set L2 6.2 %, "
        "length -6.4 %; mechanism check 6.5 %; threshold check 6.5 %. "
        "The paper-size paper set (full mode, 900 parcels; measured 2026-12-22, report in "
        "docs/measured/fig4_bank_friction_full) comes to rest at 11.3 h (7223 steps, "
        "1871 s wall), with L2 5.44 %, Linf 19.2 %, length +0.4 %, near the boom -11.7 %, "
        "mu_fit 0.36: it misses L2, Linf and the thickness near the boom (2026-12-17, "
        "before the faster solve: 14.3 h, L2 5.03 %, near the boom -11.0 %); the "
        "paper-size other set passes (L2 4.0 %, length -2.1 %, mu_fit 0.28). "
        "Why (the study verification/fig4_aspect_ratio.py, on the quick geometry, each run "
        "to rest, with the hold): the fitted bank coefficient follows the stoppage's dimensional "
        "thresholds in units of the parcel size. With every threshold x f (the critical "
        "speed and delta_c of eq. 50, the stop and rest speeds, Delta_min; the damping "
        "time / f) it rises with f, with no plateau above f = 1 (paper set 0.24 / 0.28 / "
        "0.37 at f = 0.5 / 1 / 2), and at f = 0.5 every set is thick (L2 5.9-6.3 %, mu "
        "0.22-0.24, the paper set's 6.1 % included; single runs of the study, each "
        "resolved to about 1 point of L2 and 0.02 of mu); the paper set on 18.75 m parcels "
        "misses too (L2 6.3 %, mu 0.24; on 37.5 m parcels 3.9 %, 0.33). So the quick paper "
        "set's pass is where the paper's thresholds stop the jam on 25 m parcels, not an "
        "answer that holds for smaller thresholds or parcels; thresholds x 4/3 pass the "
        "three swept sets (L2 3.0-4.4 %), but that is the same kind of choice, and it is "
        "not adopted. The fitted coefficient also follows the yield ellipse's e (1.5: both "
        "sets within 5 %; 2.5: both worse); the case keeps the paper's e = 2 and "
        "thresholds. The case stays an expected failure: the non-paper set, the mechanism "
        "check and the threshold check miss the target, and the paper set's pass does "
        "not survive smaller thresholds or parcels, nor round-off (the paper-size set, "
        "on 50 m parcels, fits mu 0.36 and is 11 % thin at the boom, as the quick paper "
        "set is with thresholds x 2)"
    ),
)


if __name__ == "__main__":  # pragma: no cover
    import sys

    res = CASE.run(
        Path(sys.argv[1] if len(sys.argv) > 1 else "fig4_out"), quick="--quick" in sys.argv
    )
    for note in res.notes:
        print(note)
    for m in res.metrics:
        print(f"{m.name}: {m.value:.4g} (tol {m.tolerance:g}) {'PASS' if m.passed else 'FAIL'}")
    print(res.status, res.xfail_reason)
