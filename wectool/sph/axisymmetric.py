"""Axisymmetric (r-z) SPH: a heaving float of revolution in calm water as a 2D run.

Why r-z and not a 3D wedge. Both were weighed for Case130 at dp = 3 cm (tank radius
3.6 m, depth 1.5 m):

- a thin 3D wedge with rotationally periodic sides keeps the 3D equations, but its
  particles fill a sector whose width falls below dp near the axis: the rotated halo
  copies of a particle at r < dp/theta sit closer than dp to one another, an over-dense
  ring at r = 0 (the spurious jet or void the axis test looks for) unless the lattice is
  thinned there by hand; and it stays 3D in cost: a sector wide enough for the kernel
  at r = 3.6 m (theta ~ 4 deg) holds ~25k particles plus as many halo copies, each with
  ~300 neighbours (h/dp = 2.08);
- the r-z formulation has ~7k particles with ~56 neighbours each (h/dp = 2.12, the
  presets' coefh 1.5: see wec), ~40x less work per step, and its axis is a plain mirror
  plane.

So the r-z formulation is used. The x coordinate is the radius r >= 0, z is up.

Formulation (no swirl). Particle i is a ring of mass M_i = 2*pi*r0_i*m (m = rho0*dp^2,
r0_i its radius when created, then traded between neighbours by :mod:`ringexchange`), volume V_i = M_i/rho_i and meridian area
A_i = V_i/(2*pi*r_i) = m*w_i/rho_i with w_i = r0_i/r_i. Kernel sums run over the meridian
half-plane, completed across the axis by mirror images (r -> -r, u_r -> -u_r): in a
swirl-free axisymmetric flow every field is even in r except u_r, which is odd, so the
mirrored fields are smooth through the axis and the 2D kernel sums stay complete there.
In cylindrical coordinates

    drho/dt = -rho*(1/r)*div(r*v)               (div, grad: planar r-z operators)
    dv/dt   = -grad p / rho + g                 (no hoop term in the pressure gradient)

The momentum equation keeps the planar SPH gradient of :mod:`physics` (its p_a + p_b form
is insensitive to the large hydrostatic background pressure; a hoop force p/r would have
to cancel it to a fraction of a percent near the axis), with neighbour masses m*w_b.
Continuity takes the divergence that is compatible with that gradient between real
particles (the pressure work of the two balances the internal energy change):

    div_a v = (1/r_a) sum_b A_b (r_b*v_b - r_a*v_a).grad_a W_ab   (r_b signed: mirror
                                                                    images have r < 0)

(the sum of r_b*v_b over a complete kernel is grad(r*v) to first order; r_a >= r_min,
see below; the pairs with mirror images, within 2h of the axis, do not balance exactly:
the compatible partner of signed r_b would be a gradient of the odd extension of p). The
naive alternative, the planar divergence plus a separate hoop term -rho*u_r/r, is not
compatible: tried here, it let the square lattice's settling noise grow into a jet on the
axis within 3 s of still water. The hoop parts of the artificial viscosity and of the
delta-SPH diffusion (both numerical regularisations, O(h)) are left out. The fluid force
on a boundary ring k is M_k*dv_k/dt; summed over a body its z component is the heave
force, its radial components cancel around each ring.

Near the axis. The divergence divides by r_a, so it amplifies the particles' noise where
r_a is small; weights and divergence use r >= r_min = dp/2, the radius of the first
column of particles. With dp/4 particles that wandered towards the axis opened a void
under the heaving float (Case130, dp = 0.05 m, at 6-8 s). But inside r_min the clipped
divergence is wrong. The earlier form, sum_b A_b ((r_b/r~_a) v_b - v_a).grad W
with r~_a = max(r_a, r_min), is there (r_a/r_min) div v + (1 - r_a/r_min) v_a.sum_b A_b
grad W: on the axis it loses the divergence (the even field r*u and the odd r*w have no
gradient at r = 0, while (1/r) d(r u)/dr -> 2 du/dr) and keeps a term in the particle's own
velocity that a uniform translation does not cancel where the kernel sum is uneven (at a
wall). Case130 at dp = 0.03 m (26 s run, 2.2e-4 s steps)
blew up at 6.18 s with a jet on the axis under the float; traced back from saved states,
it began at 5.22 s with one first-column particle at r = 0.0004 m, 3 cm under the float's
bottom: it rose towards the bottom at up to 600 m/s^2 while its density fell from 998.5 to
988 kg/m^3 (-17 kPa, suction), went through the hull's boundary layers at 4.9 m/s and out
inside the hull at 7 m/s; the disturbed axis then gathered rings from r0 = 0.1-0.17 m at r
= 0.01-0.05 m (w = r0/r up to 7) and the density collapsed at 6.18 s. So below r_min the
divergence is blended with its on-axis limit, the planar SPH estimate of 2 du/dr + dw/dz:

    div_a v = (1/r~_a) sum_b A_b (r_b v_b - r_a v_a).grad W
              + (1 - r_a/r~_a) sum_b A_b (2 (u_b - u_a) d/dr + (w_b - w_a) d/dz) W,
    r~_a = max(r_a, r_min)

exact in the limit r_a -> 0, the old form beyond r_min, continuous at r_min, and
Galilean invariant. A particle moved from dp/2 to 0.05 dp in a lattice now sees 0.86 of
the divergence of u = a r, w = b z (before: 0.10; tests/test_sph_axisymmetric.py).
Measured on Case130 at dp = 0.03 m from the state at 3 s: the near-axis (r < 2h) fluid
stays at 0.2-0.4 m/s through 6.6 s, the float moving at up to 0.39 m/s (before: 1-8 m/s
from 5.1 s, and the blow-up); the full run now goes on to 13.56 s.

Rings drift towards the axis under the float. Fixed ring masses and isotropic particles
cannot follow a ring that is stretched along the axis, so the column under the float
(r < 0.12 m) fills with heavy rings: w = r0/r up to 2.3 at 7 s and 2-5 at 13.5 s (dp 0.03
m), rings from r0 = 0.1-0.3 m at r = 0.02-0.11 m (40 particles there instead of 64 at 7 s).
A heavy ring pushes its light neighbours w times harder than they push back; fluid is
pressed into the float's bottom on the axis (from 7.2 s) and gets inside the hull, and at
13.56 s the density reaches 1225 kg/m^3 there; at dp 0.04 m the run stopped at 14.4 s.
Kept, a partial remedy: the conservative ring-mass exchange of :mod:`ringexchange` (w
diffused between fluid neighbours near the axis, D = 4.6e-4*h*c0 = 1e-3 m^2/s at dp 0.04
m). Case130 at dp 0.04 m from rest (no settling): without it w reached 3.2 with 30 rings
above w = 1.5 by 15 s; with it one run went through the 26 s (w <= 2.9, at most 16 rings
above 1.5, the near-axis fluid below 0.64 m/s, density below 1011 kg/m^3), but the same
scene through `wectool run` (1 s of settling first) stopped at 18.75 s: a ring from r0 =
0.12 m had reached r = 0.012 m (w = 10) under the float, its neighbours heavy too (w =
3-6), so the exchange, which only evens w out between neighbours, could not lighten it;
beyond w ~ 6 a ring's meridian area (w dp^2) is wider than its kernel and it loses its
neighbours. A 3x stronger exchange stirred the axis and a particle left the tank at 13 s.
A smoothing length h*sqrt(w) (at most 2h, pairs at the mean) for heavy rings, with the
exchange: the run from rest left the tank at 7.5 s (w = 11 by 7 s). Tried and not kept (each from a
state of the dp 0.03 m run, 1 thread): resetting r0 to r (at 6.0 s with the earlier
divergence; not mass conserving, a diagnostic) passed 6.18 s, but the axis stayed at 1 m/s
and w was back at 2.5 within 0.3 s; the same exchange 200x stronger (D = delta*h*c0), from
8 s: w fell from 2.1 to 1.1 within 0.1 s, but the sudden change of the meridian areas
stirred the axis to 1.4-1.6 m/s and a particle went through the floor on the axis at 8.85
s; a hoop term -nu*u/r^2 with the artificial viscosity's nu = alpha*h*c0/8, from 4 s to
7.1 s: the heavy rings grew as without it (12 with w > 1.5 at 7 s, 13 without); the
difference form without the blend (from the disturbed state at 5.0 s) still had 4 m/s on
the axis at 5.3 s (it makes a particle on the axis incompressible).

Kept with the exchange: rings heavier than w = 2 split in two along the axis
(:mod:`ringsplit`), so no ring stays heavy. Case130 at dp 0.04 m through `wectool run`
then ran the whole 26 s once (17 splits, 7303 -> 7320 particles; d1_z 0.902, d1_v 0.906
against the Cummins/BEM model), but after the pair lists (:mod:`pairlist`) changed the
summation order it stopped at 18.46 s (a particle through the floor on the axis; d1_z
0.901 up to there): which of the two a run does is decided by round-off. From rest
without settling the same scene left the tank at 20.5 s (a jet down the axis into the
floor from 16.5 s; the exchange alone had gone through 26 s there), and at dp 0.03 m a
particle left the tank at 14.5 s (was 13.56 s; 104 splits, 12516 -> 12620 particles, the
step falling from 2.2e-4 to 1.4e-4 s in the last 0.1 s; d1_z 0.918 up to there): the axis
is still where these runs fail first. Tried and not kept: the momentum equation's z
component in the form that makes the ring forces of a pair equal and opposite (z momentum
conserved exactly: m*w_b*((r~_b/r~_a)*p_a + p_b)/(rho_a rho_b), with the matching
continuity sb*(w_a - w_b)*dz): the still water of the axis test reached 1 m/s near the
axis (limit 0.038 m/s), with or without the matching continuity; the factor r~_b/r~_a, up
to ~5 within 2h of the axis, amplifies the background pressure's zeroth-order term there.

How the axis runs fail, traced at dp 0.05 m (Case130, the float ballasted to its draft;
stopped at 18.16 s, density 1201 kg/m^3): the blow-up is inside the hull, where two fluid
particles had been trapped since 11.06 s. One of them, a light ring (w = 0.76) 0.02-0.04 m
from the axis under the float's bottom, was pressed up against the bottom from 10.25 s by a
heavy ring below it (w = 1.56: +61 m/s^2 against -24 m/s^2 from its nearest boundary
particle, 0.42 dp away; +14 m/s^2 net into the wall) and went through at 0.07 m/s relative
to the bottom: the mDBC walls repel only through the pressure term, and with the Wendland
kernel that repulsion falls off inside ~0.7 dp. The fluid driven through the floor near the
axis is the same event, with the light rings (w = 0.3-0.5) that a jet spreads along the
floor. Tried and not kept: a wall guard that put fluid particles found behind the wall's
local surface plane (from the mDBC ghost vectors) back onto it, their velocity into the
wall removed. Triggered at any depth it fired 41,000 times in the 26 s (routinely on the
hull's bottom edge, where fluid sits on the corner) and the run went through; triggered
beyond 0.15 dp it fired from 12 s on (4,067 times by 19 s) and the run stopped at 19.07 s
with tension (788 kg/m^3) at the floor. At dp 0.04 m (the quick preset, `wectool run`)
the first version went through the 26 s (d1_z 0.892, d1_v 0.894) but fired 4.4 million
times, 46 per step, and 1,098 rings split (7303 -> 8401 particles): a constraint acting all
the time, not a guard. It treats the symptom; the heavy and light rings near the axis
remain. Also tried and not kept: each particle's own pressure weighted by its own meridian
area in the pair force, (A_a p_a + A_b p_b)/rho instead of A_b (p_a + p_b)/rho (a light
ring then feels a heavy neighbour's push through the mean of their areas): the axis test
still passed, but at dp 0.05 m a fluid particle was inside the hull at 4.16 s (11.06 s
without).

The lattice and the waterline. The particles stand on a lattice of columns at
r = (i + 1/2)*dp; a hull column is one whose centre lies inside the hull, and the fluid
fills the cells outside, so the fluid meets the hull at the cell face next to the true
radius, up to dp/2 away. The float's waterline radius sets its hydrostatic stiffness
(rho*g*pi*R^2), and a heaving float near resonance (Case130 at 0.6 Hz) moves as that and
its damping allow. At dp 0.05 m the WaveBot's outer column is at 0.875 m and the fluid's
first at 0.925 m: the SPH float is 0.90 m wide at the waterline, not 0.88 m, and our BEM
of a 0.90 m float gives Zi(0.6 Hz) = 1783 - 577i N s/m against 1663 - 479i (heave 7.7 %
less); the face moves with dp, to 0.875 m at dp 0.025 m, 0.87 m at 0.03 m, 0.88 m at
0.04 m. So an axisymmetric run takes dp rounded to put the face on the waterline radius
(:func:`waterline_dp`: 0.05 -> 0.0489 m, 0.03 -> 0.0303 m, 0.04 m unchanged; wec applies
it). Case130 scaled to 100 N at dp 0.05 m, one thread: d1_z 0.881 -> 0.918 against the
linear model, heave 11.7 -> 13.5 mm (linear 14.4 mm), Zi_SPH = 1821 - 329i N s/m; and
the trim to the design draft falls from -102 N (-1.2 %) to +1 N. The cone and the flat
bottom stay staircases of the lattice (their faces are not aligned).

Free-slip walls. The rest of that gap was damping: the artificial viscosity (nu ~ alpha*h*c0/8
= 5e-3 m^2/s at dp 0.0489 m) makes a Stokes layer on the hull (see :mod:`physics`), and
Re Zi_SPH was 1821 N s/m against BEM's 1663. The presets take visco_bound = 0 (no
artificial viscosity in fluid-wall pairs): the 100 N heave 13.5 -> 13.9 mm, d1_z 0.918 ->
0.928, d1_v 0.931 -> 0.951; with the 2D shifting threshold 1.95 (the float no longer
drifts up as fast, see :mod:`shifting`) 14.0 mm, d1_z 0.951, d1_v 0.966.

Kept: particle shifting (:mod:`shifting`, DualSPHysics' coefficient A = 2, on in the
axisymmetric presets). It moves each fluid ring down the gradient of the concentration
sum_b (m*w_b/rho_b) W_ab, which is where the p_a + p_b pressure force of unequal rings
side by side is unbalanced, so the rings take the spacing their meridian areas ask for and
a light ring is no longer left pressed against a wall (the boundary particles fill the
kernel there, so a ring closer to the wall than the lattice is moved back out). Case130,
the float ballasted to its draft, one thread: at dp 0.05 m no fluid particle is inside
the hull or under the floor at any check (every 0.02 s) through the 26 s (before: inside
the hull from 11.06 s, blow-up at 18.16 s); at dp 0.04 m the same through 26 s. At h/dp 1.41
(the presets before they moved to 2.12, see wec): through `wectool run` (quick preset,
dp 0.04 m) the 26 s in 665 s of stepping, 10 ring splits
(7303 -> 7313 particles), d1_z 0.889 and d1_v 0.889 against the Cummins/BEM model; at
dp 0.03 m (the paper preset; stopped at 14.5 s before) the 26 s in 1,818 s of stepping on
one core (123,254 steps, 12,516 -> 12,547 particles), d1_z 0.907 and d1_v 0.907; Case063
at dp 0.03 m, its 100 s in 98 min on one core (458,100 steps). At 2.12 the quick preset
runs Case130's 26 s in 411 s of stepping on both cores (61,869 steps, d1_z 0.939; 0.951
with the 2D free-surface threshold of shifting, 61,865 steps), and dp 0.03 m in 1,667 s on
one core (81,538 steps). The shifting costs one pass over the pair lists per step, ~13 %
of a step (0.63 of 4.7 ms, Case063 quick, one thread, `benchmarks/sph_phases.py`).

Energy near the axis. Between real rings the momentum and continuity above are a
compatible pair: the pressure work of a pair is the internal energy it stores
(tests/test_sph_axisymmetric.py). The pairs with the axis mirror images are not (their
compatible momentum would be the gradient of the odd extension of p, zeroth-order wrong
with the hydrostatic pressure in it; the compatible continuity, the even extension of
r*w, overstates dw/dz 2-3 times in the first column), and :func:`pressure_work_imbalance`
measures the energy they make. Case130 (800 N at 0.6 Hz, the quarter-domain test's tank,
free-slip walls, mean over each of the last two periods): at dp 0.1467 m the mirror pairs
make +3.5 to +5.9 W and the pairs between real rings (the blend below r_min, the density
ratio of a pair) +0.1 to +6 W, against the 213-251 W the float gives the water (3-5 %); at
0.0978 m 2.5-5.3 W of 187-211 W (1.3-2.5 %). It is not what makes the r-z float heave
more than the 3D quarter domain at the same dp (134 vs 121 mm at 0.1467 m, 118 vs 109 mm
at 0.0978 m). That comparison is made at the coarse SPH float's resonance (its reactance
-omega^2*M - Re(F/z) is ~0 at 0.6 Hz), where it heaves as 1/damping, so any sink of a few
per cent moves it: taking the imbalance out of the kinetic energy of the fluid within 2h
of the axis at every step (a thermostat, not kept) gives 123 and 114 mm (damping 1,503 ->
1,660 and 1,729 -> 1,787 N s/m; the 3D run at 0.0978 m 1,862), but putting it back into
the internal energy instead (a uniform compression rate of that fluid, so the pair terms
conserve energy exactly) leaves 135 mm at 0.1467 m, and over h/dp the imbalance does not
follow the heave: at 1.41 (99 mm) the pair terms make +2.1 and +3.8 W in the two periods,
at 2.83 (147 mm) they take 11 and 19 W out.

What the same-dp gap to the 3D quarter domain is (the r-z float heaves 8-11 % more): the
force on the float, not the wave it makes. Heaved by 0.1 m at 0.6 Hz (prescribed, the
quarter-domain test's tank, dp 0.1467 m, free-slip walls, fitted over the last two whole
periods of 8 s), both floats make the same wave: |eta/z| at r = 1.5 and 2 m 0.425 and 0.352
in r-z, 0.428 and 0.355 in 3D at h/dp 1.73; 0.360 and 0.312 in both at the presets' 2.12.
Fitted period by period over 4-8 s, the 3D wave at 2 m goes from 0.343 to 0.388 (h/dp 1.73;
the r-z one 0.344 to 0.352): a fit over 5-8 s had put the 3D wave 6 % higher and the r-z
float in the wrong as radiating too little. For that same wave the force differs: from the force,
damping 1,630 vs 1,822 N s/m and added mass 712 vs 645 kg at h/dp 1.73, 1,060 vs 1,256 and
783 vs 821 at 2.12 (BEM 1,664 and 696; the 3D figures move 2-3 % between runs on two
threads). One reason is in the pair forces between fluid and hull rings: ring a pushes hull
ring k with m*w_a, k pushes a with m*w_k, so they are not equal and opposite (their ratio is
r_k/r_a), and the momentum the fluid takes from the hull, -sum_a M_a dv_a/dt over those pairs,
is not the hull's force sum_k M_k dv_k/dt: 9,895 against 8,584 N on average over the heave
(h/dp 2.12; at 0.0489 m 8,735 against 8,431 N; the float's weight 8,417 N). Taken as the float's force (a
scratch option of the kernel), that reaction has the 3D float's damping (1,842 and 1,189 N
s/m) but not its reactance (added mass 635 and 698 kg): free-floating, the heave 100.6 vs
103.6 mm at h/dp 1.73 and 118.2 vs 121.4 mm at 2.12, but 8-9 degrees out of phase with the
3D float, d1_z 0.928 and 0.932; the mean of the two forces 107.0 and 125.5 mm, d1_z 0.959 and
0.958 (the hull's force: 114.4 and 133.6 mm, the phase within 1 degree, d1_z 0.955 and
0.954). No way of taking the force from the r-z flow reproduces the 3D float's, and the
pressure integrated over the hull's surface (a linear fit of the fluid pressure at each
surface point) cannot arbitrate: it gives 1,130 N s/m in r-z and 768 N s/m along the 3D
quarter's diagonal, whose pair forces give 1,225. For a flat-bottomed cylinder of the same
radius and draft, whose faces lie on the r-z lattice, it is the other way round: at h/dp
1.73 the r-z wave is 4-7 % below the 3D one at 1.5-2.5 m (0.288, 0.244, 0.200 against 0.309,
0.253, 0.213) and its force's damping 4 % above (1,548 vs 1,488 N s/m). At 6 dp per radius
the two discretisations differ by several per cent in the near field, and the free float,
forced at its resonance (its reactance -omega^2*M - Re(F/z) is ~0 at 0.6 Hz), heaves as
1/damping. An r-z WaveBot with every radius 2.9 % larger (dp 0.1509 m, rounded to its
waterline) reproduces the 3D run of the true one (h/dp 1.73: heave 105.3 vs 103.6 mm, d1_z
0.982, force +0.3 %). At rest the 3D float carries 9,020 N on its 8,417 N weight at 0.1467 m
(+7.2 %; its lattice hole is 1.5 % over the hull's volume), the r-z one 8,459 N; at 0.0978 m
8,459 and 8,325 N. The quasi-static stiffness (the float pushed down dp/2 over 8 s at h/dp
2.12, as tests/test_sph_axisymmetric.py does) is 0.885 and 0.846 of rho*g*A_wp (3D, r-z) at
0.1467 m and 1.014 and 0.937 at 0.0978 m. Measured and ruled out as causes: the tank (a
radius of 10.8 m, or 4.8 m of damping, moves the r-z heave by under 0.4 mm at 0.1467 m); the
walls (viscous in both modes at 0.1467 m: 126 vs 117 mm, force +8.3 %, d1_z 0.960); h (both
floats move 17 % from h/dp 1.73 to 2.12); the artificial viscosity (alpha 0.005: r-z 115.5,
3D 104.8 mm) and the delta-SPH diffusion (delta 0.05: 3D 103.5 mm); the ring-mass exchange
and the energy imbalance of the fluid pairs (real and mirror, 2.4 W of the 78 W the float
gives the water at h/dp 2.12). Shifting moves a quarter of it: without it in both modes (h/dp 1.73) 116.0 vs 107.7 mm
(+7.7 % instead of +10.4 %, force +4.7 %, d1_z 0.962). Boundary rings on the hull's level
sets instead of the lattice (a scratch test) left the r-z damping (1,727 N s/m at 0.0978 m)
and so the heave (117.6 mm), and let the float drift up 17.5 mm: not kept. The gap shrinks with dp
and turns. Over 3-6 s of a 6 s run (the quarter-domain tests' tank) the r-z heave is 134, 118,
102, 108, 105.5 and 107.5 mm at dp 0.1467, 0.0978, 0.0733, 0.0489, 0.0367 and 0.0303 m, the 3D
one 121 and 109 mm at the first two; at 0.0733 m (the 3D quarter 250,040 particles, 3.99 s in
98 min on both cores after 25 min of settling) the 3D float heaves 5.7 % more over 2.3-4 s
(101.2 vs 95.7 mm, the force 6.7 % more; d1_z 0.964, d1_v 0.960 over 0.5-4 s) while |eta/z| at
1.5 and 2 m is 0.385 and 0.329 in r-z, 0.376 and 0.326 in 3D: at the same dp the two modes
differ by 5-10 % in the float's force, either way, for the same wave. Over that 2.3-4 s the r-z
float at 0.0489, 0.0367 and 0.0303 m heaves 101.9, 100.4 and 101.3 mm, within 0.7 % of the 3D
quarter at 0.0733 m, its force (1,510-1,519 N) 2.4-3.0 % under the 3D one's (1,556 N); the
r-z float at 0.0733 m is 5.5 % under them. Against the r-z run at 0.0303 m, d1_z over 0.5-4 s
is 0.881, 0.947, 0.976, 0.996 and 0.996 at dp 0.1467, 0.0978, 0.0733, 0.0489 and 0.0367 m (d1_v
0.885, 0.947, 0.976, 0.993, 0.995).
Between them the r-z heave is not monotonic in dp. At dp = 0.88/n, n = 10, 11, 12, 13, 14,
15, 16 and 18 (0.088-0.0489 m; the same tank and settings), it is 111.6, 107.0, 95.7, 96.9,
107.1, 105.6, 105.3 and 101.9 mm over 2.3-4 s. The damping in the float's force over 3-6 s is
1,696, 1,798, 1,999, 1,997, 1,786, 1,851, 1,830 and 1,899 N s/m (1,947 at 0.0367 m), and
already in the first period the float heaves 64.5 and 65.1 mm at n = 12 and 13, against
67.6-69.8 mm at n = 11 and 14.
So the same-dp pair at 0.0733 m met the r-z float at the worst dp of the range. Already over
1-2.67 s (one period of the force, from 1 s) the float heaves 72.9 and 73.1 mm at n = 12 and
13, 78.7 and 76.7 mm at 11 and 14; over 2.3-4 s it makes at 12 and 13 a larger wave per unit
heave at r = 1.5 m (|eta/z| 0.386 and 0.389, against 0.365 and 0.354 at 11 and 14),
so the extra damping is radiated, not dissipated. Ruled out, each at n = 12 over 2.3-4 s
(95.7 mm): the tank's radius (99 or 100 columns instead of 98: 95.7 mm; n = 14 with 113
instead of 115: 107.1 mm, unchanged) and the alignment of the hull's lower faces with the
lattice (bottom radius 0.38 m, the knee at 0.18 m or the draft at 0.55 m: 97.2, 96.8 and
98.4 mm). A small part of it is the deck: at n = 11-13 the hull's top, 0.2 m above still
water (2.5-2.95 dp), is within the kernel of the waterline fluid, and the boundary particles
by that corner take their mDBC ghosts across the deck, into the air. With a 0.4 m freeboard
the heave is 109.5, 98.7, 100.2, 106.9, 106.4 and 101.9 mm at n = 11, 12, 13, 14, 16 and 18
(+2.5, +3.0, +3.3, -0.2, +1.1 and 0 mm): the converged float does not feel it, and the dip
stays (8 %). The 3D quarter is stored at 0.0733 m (tests/data/case130_quarter_3d_n12.csv:
250,040 particles, 4.05 s, 6,317 steps, 2 h 15 min on both cores with 25 min of settling)
and at 0.08 m (_n11.csv: 194,688 particles, 1 h 29 min). The two 3D floats agree (d1_z 0.987,
heave 102.3 and 101.2 mm over 2.3-4 s, phase -79.4 and -80.8 degrees), the 3D damping and
reactance in the force 1,916 and 1,946, -457 and -414 N s/m (X = omega*M - Im(F/v)). Against
the 0.08 m run the r-z float at the same dp has d1_z 0.971, d1_v 0.973, the force +1.4 %
(107.0 mm, 2.4 degrees behind); against the 0.0733 m run the r-z float at 0.0489 m has d1_z
0.977 and d1_v 0.974 from 0.5 s, the force -2.4 % over the second half (0.0367 m: 0.976,
0.977, -2.9 %), and lags by 2.7 degrees (4.1 behind the 0.08 m run). Over 2.3-4 s the
converged r-z float's damping is within 4 % of the 3D ones' (1,989 N s/m) but its reactance
is not (-292 N s/m): it is as if its stiffness were 2.0-2.6 % lower or its added mass 33-44 kg
higher (the 3D ones' -414 and -457 are near the linear model's omega*(M + A) - K/omega =
-473 N s/m), and its quasi-static stiffness at 0.0489 m is 3.6 % under the hydrostatic one
(tests/test_sph_axisymmetric.py, test_hydrostatic_stiffness_below_dp). A spring of 3 % of
rho*g*A_wp (716 N/m) added to the r-z float as an external force (a what-if, not kept) gives
d1_z 0.986 and d1_v 0.986 against the 0.0733 m run (0.985, 0.988 against the 0.08 m one),
the fluid force then 3.5 % under, by about the spring's own 72 N at 0.1 m; at the same dp
d1_z 0.979 (0.08 m, force -0.1 %) and 0.972 (0.0733 m). So the r-z float's hydrostatic
stiffness short by ~3 % is what is left between the converged r-z and the 3D floats; where
the r-z fluid force loses it is not found. It is not the hull's shape, the shifting, dp or the
tank: in that test (the float pushed down dp/2 over 4 s, dp 0.88/n, a 3.6 m tank) the force
rises by 0.969, 0.962 and 0.972 of the hydrostatic rise at n = 12, 18 and 24, 0.964 without
shifting (n = 18), 0.966 for a WaveBot whose wall goes down to 0.33 m, 0.972 for a plain
cylinder of radius 0.88 m and draft 0.53 m, and 0.956 in a 7.2 m tank; pushed down dp/4, dp and
2 dp at n = 18, 0.943, 0.973 and 0.958. It is not the pair sums' integration of a pressure:
the float fixed in the water settled 0.5 s (n = 18), a uniform 100 or 500 Pa added to every
fluid ring's pressure (its density through the Tait equation; the mDBC walls follow) raises
the float's force by 1.023 of Delta p*pi*R^2. So the fluid's pressure at the hull rises ~6 %
less than the hydrostatic increment when the float is pushed down. Whether the 3D float has converged below 0.0733 m
is not known; that needs the finer 3D run.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def meridian_weights(src, pos, r0, r_min, w):
    """w[k] = r0/r of the real particle behind neighbour-view entry k (its mass per unit
    meridian area is m*w[k])."""
    for k in prange(src.shape[0]):
        i = src[k]
        w[k] = r0[i] / max(abs(pos[0, i]), r_min)


def ring_masses(particles, stop: int | None = None) -> np.ndarray:
    """Mass of each particle's ring, 2*pi*r0*m [kg] (of the first ``stop`` particles)."""
    return 2.0 * math.pi * particles.r0[:stop] * particles.mass


def waterline_dp(hull, dp: float) -> float:
    """dp [m] rounded so the hull's waterline radius R is a whole number of lattice cells,
    R/round(R/dp) (at least 2): the lattice puts its columns at r = (i + 1/2)*dp, so the
    face between the hull's outer column and the fluid's first one is then at R."""
    radius = float(hull.radius_at(0.0)[0]) or hull.max_radius
    return radius / max(2, round(radius / dp))


def pressure_work_imbalance(sim) -> tuple[float, float]:
    """Energy the pressure and continuity pair terms of the fluid make or destroy now [W]:
    sum_a M_a (v_a.dv_a/dt + p_a/rho_a^2 drho_a/dt) over the fluid-fluid pair terms (no
    viscosity, diffusion or walls), for the pairs between real rings and for the pairs with
    axis mirror images. A compatible scheme gives 0 (the pressure work balances the
    internal energy change, see the module doc); the mirror pairs do not (positive: the
    scheme feeds the flow). Numpy and a k-d tree: a diagnostic, not for every step."""
    from scipy.spatial import cKDTree

    from .kernels import gradient_constant, wendland_f
    from .physics import pressure

    s, p = sim.settings, sim.particles
    h, m, r_min = s.h, s.mass, sim.r_min
    fk = gradient_constant(h, 2)
    r, z = p.pos[0, p.nb:], p.pos[2, p.nb:]
    u, w, rho = p.vel[0, p.nb:], p.vel[2, p.nb:], p.rho[p.nb:]
    pres, r0, rings = pressure(rho, s, sim.c0), p.r0[p.nb:], ring_masses(p)[p.nb:]
    weight = r0 / np.maximum(r, r_min)
    targets = cKDTree(np.c_[r, z])
    out = []
    for sign in (1.0, -1.0):  # the real rings, then their images r -> -r, u -> -u
        pairs = targets.query_ball_tree(cKDTree(np.c_[sign * r, z]), 2.0 * h)
        a = np.repeat(np.arange(len(r)), [len(q) for q in pairs])
        b = np.concatenate([np.asarray(q, np.int64) for q in pairs]) if len(a) else a
        if sign > 0:
            a, b = a[a != b], b[a != b]
        dx, dz = r[a] - sign * r[b], z[a] - z[b]
        f = wendland_f(np.hypot(dx, dz) / h, fk)  # gradW = f*r_vec
        mw = m * weight[b]
        coef = (pres[a] + pres[b]) / (rho[a] * rho[b]) * f
        inv = 1.0 / np.maximum(r[a], r_min)
        ta, sb = r[a] * inv, sign * r[b] * inv
        ub = sign * u[b]
        blend = 2.0 * (u[a] - ub) * dx + (w[a] - w[b]) * dz
        div = (ta * u[a] - sb * ub) * dx + (ta * w[a] - sb * w[b]) * dz + (1.0 - ta) * blend
        power = rings[a] * mw * (-coef * (u[a] * dx + w[a] * dz) + pres[a] / rho[a] ** 2 * f * div)
        out.append(float(power.sum()))
    return out[0], out[1]


def why_not(scene) -> str | None:
    """Why a scene cannot run as an axisymmetric r-z tank (None if it can): the hull must
    be a surface of revolution, the float heave only, the water calm."""
    from ..hull import AxisymmetricHull

    if scene.waves is not None or scene.test not in ("forced_radiation", "free_decay"):
        return f"test {scene.test!r} has waves, which are not axisymmetric"
    if not isinstance(scene.device.hull, AxisymmetricHull):
        return "the hull is a mesh, not a surface of revolution (an axisymmetric hull profile)"
    if tuple(scene.device.dofs) != ("heave",):
        return f"the float moves in {list(scene.device.dofs)}; an axisymmetric run is heave only"
    return None
