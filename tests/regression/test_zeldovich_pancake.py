"""Hydro in comoving variables (issue 4), against analytic answers.

1. The gas Zel'dovich pancake (Zel'dovich 1970; Bryan et al. 1995) in an Einstein-de
   Sitter box, gas only with self-gravity (TreePM), cold (u = 1e-7, sound speed 3e-4 of
   the flow's 0.16), on a 20^3 lattice from a = 0.1 to 0.8, caustic at a = 1, on 2 ranks
   (the solution: scripts/virial_analysis/pancake.py). Against the exact Zel'dovich flow
   at a = 0.2, 0.4, 0.8: positions, comoving density and GADGET's snapshot velocity
   sqrt(a) dx/dt; gas that was never compressed physically keeps its entropy (the
   viscosity must see the Hubble flow: without it every pair approaching in comoving
   coordinates would be heated, cos(kq) > 0) and its u follows the adiabat
   u ∝ rho_phys^(gamma-1) of the analytic density.
2. A uniform gas lattice in the expanding box (hydro only): velocities stay zero and
   u a^2 constant (gamma 5/3: T ∝ rho_phys^(2/3) ∝ a^-2) to round-off, in the snapshots
   and in energy.csv's e_therm (the physical sum m u).
3. A standing sound wave in the expanding box (hydro only, gamma 5/3), where pressure is
   all there is: in comoving variables dx/dt = p / a^2 and dp/dt = a^(3 - 3 gamma) h with
   h = -grad_x P_c / rho_c a function of the comoving state alone, so for gamma = 5/3, in
   tau = int dt / a^2 (the drift factor), the comoving flow is that of a static box: the
   wave's displacement is xi0 cos(omega tau(a)), omega = c_c k for c_c = sqrt(gamma P_c /
   rho_c), constant (SPH's discrete sound speed is 4% below c_c at this resolution, as in
   a static box). A wrong hydro kick factor or a-factor in the pressure force makes the
   phase nonlinear in tau, and no single frequency fits.
4. The same sound wave from ICs that give the entropy (Flag_Entropy_ICs 1): GADGET-2 takes
   the ICs' A as the entropy of the physical density, rho / a^3, with no conversion
   (init.c), and so must virial. ICs holding the u run's t = 0 Entropy must keep it bit
   for bit and give the u run's final snapshot.

Tolerances, calibrated at 1.5 to 2 times what 2 ranks measure (1 rank agrees; numbers in
tests/regression/CMakeLists.txt and docs/validation.md), per snapshot a = 0.2 / 0.4 / 0.8:
positions within 0.5% / 1.5% / 4% of a lattice spacing and snapshot velocities within
1% / 2% / 4% of the amplitude H0 / (k a_c) (the largest errors sit in the core, where the
viscously heated gas's pressure acts); the comoving density within 1% / 2% / 6% (median)
and 1.5% / 5% / 25% (largest). The density's error is the kernel's, not the flow's: the
SPH sum on the initial lattice is 0.4% above the mean, and the kernel (support 2.2
lattice spacings at the mean density, 2.7 in the rarefied gas at a = 0.8) smooths the
profile, most at the peak, narrower than H at a = 0.8 (4.34 of the mean for the exact
4.77). u of the never-compressed gas follows the adiabat of the analytic density within
0.5% / 1% / 2% (median) and 1% / 3.3% / 4% (largest): gamma - 1 times the density's
error there, as u = A rho^(gamma-1) with A unchanged (held to 1e-10: no viscous heating)."""
import numpy as np

from harness import Checks, read_energy, read_snapshot, run, write_params
from virial_analysis import pancake as P

checks = Checks("zeldovich_pancake")
work = checks.work
n, a_begin, a_end, a_caustic, u_begin = 20, 0.1, 0.8, 1.0, 1e-7
spacing = P.BOX / n
amplitude = P.HUBBLE0 / (P.K * a_caustic)  # of the snapshot velocity

# ---------------------------------------------------------------- 1. the pancake
P.write_ics(work / "pancake.hdf5", n, a_begin, a_caustic, u_begin)
out = work / "out"
params = write_params(work / "pancake.param", P.parameters(work / "pancake", out, n, a_begin, a_end))
proc = run([params], ranks=2)
print("\n".join(line for line in proc.stdout.splitlines() if "comoving" in line or "done" in line))

# Per snapshot: positions (spacings), velocities (of the amplitude), density (median,
# largest relative), u against the adiabat (median, largest relative).
tolerances = {0.2: (0.005, 0.01, (0.01, 0.015), (0.005, 0.01)),
              0.4: (0.015, 0.02, (0.02, 0.05), (0.01, 0.033)),
              0.8: (0.04, 0.04, (0.06, 0.25), (0.02, 0.04))}
start = P.compare(out / "snapshot_000.hdf5", n, a_begin, a_caustic, u_begin)
checks.check(np.allclose(start["u"], u_begin, rtol=1e-12), "the ICs' InternalEnergy is not read as physical u")
for number, a_expected in enumerate([0.2, 0.4, 0.8], start=1):
    c = P.compare(out / f"snapshot_{number:03d}.hdf5", n, a_begin, a_caustic, u_begin)
    a = c["a"]
    checks.check(abs(a - a_expected) < 1e-9, f"snapshot {number} at a = {a}, not {a_expected}")
    position = np.max(np.abs(c["position_error"])) / spacing
    density = np.abs(c["density"] / c["density_exact"] - 1)
    velocity = np.max(np.abs(c["velocity"] - c["velocity_exact"])) / amplitude
    # Gas never compressed physically, one kernel support (in q) away from where it was.
    support_q = c["support"] * c["density"] / P.MEAN_DENSITY  # H in Lagrangian units: dq/dx = rho_c / mean
    distance = np.minimum(c["q"], P.BOX - c["q"])  # from the pancake at q = 0
    clear = P.never_converging(np.maximum(distance - support_q, 0), a, a_caustic)
    entropy = np.max(np.abs(c["entropy"][clear] / start["entropy"][clear] - 1))
    adiabat = np.abs(c["u"][clear] / c["u_exact"][clear] - 1)
    heated = np.max(c["u"] / c["u_exact"])
    print(f"a = {a:.3f}: positions within {position:.4f} spacings; density error median {np.median(density):.4f}, "
          f"largest {density.max():.4f} (peak {c['density'].max() / P.MEAN_DENSITY:.3f} of mean, exact "
          f"{c['density_exact'].max() / P.MEAN_DENSITY:.3f}); velocity within {velocity:.4f} of the amplitude; "
          f"{clear.sum()} never-compressed particles: entropy changed by {entropy:.1e}, u against the adiabat "
          f"median {np.median(adiabat):.4f}, largest {adiabat.max():.4f}; most heated gas at {heated:.3g} x the adiabat; "
          f"largest y/z displacement {c['across']:.1e}")
    position_tol, velocity_tol, (median_tol, max_tol), (adiabat_median_tol, adiabat_max_tol) = tolerances[a_expected]
    checks.check(position < position_tol,
                 f"a = {a:.3f}: positions off the Zel'dovich solution by {position:.4f} spacings (< {position_tol})")
    checks.check(np.median(density) < median_tol and density.max() < max_tol,
                 f"a = {a:.3f}: density error median {np.median(density):.4f} (< {median_tol}), "
                 f"largest {density.max():.4f} (< {max_tol})")
    checks.check(velocity < velocity_tol, f"a = {a:.3f}: velocity off by {velocity:.4f} of the amplitude "
                                          f"(< {velocity_tol})")
    checks.check(clear.sum() > n ** 3 / 4, f"a = {a:.3f}: only {clear.sum()} never-compressed particles to check")
    checks.check(entropy < 1e-10, f"a = {a:.3f}: gas that was never compressed changed its entropy by {entropy:.2e}")
    checks.check(np.median(adiabat) < adiabat_median_tol and adiabat.max() < adiabat_max_tol,
                 f"a = {a:.3f}: u off the adiabat by {np.median(adiabat):.4f} (median, < {adiabat_median_tol}), "
                 f"{adiabat.max():.4f} (largest, < {adiabat_max_tol})")

# ---------------------------------------------------------------- 2. the uniform lattice
m = 12
P.write_ics(work / "uniform.hdf5", m, a_begin, a_caustic, u_begin, perturbed=False)
uniform_out = work / "uniform_out"
params = write_params(work / "uniform.param", P.parameters(work / "uniform", uniform_out, m, a_begin, a_end,
                                                           Physics="hydro", MaxSizeTimestep=0.1,
                                                           MaxNumNgbDeviation=1e-6))
run([params], ranks=2)
first = read_snapshot(uniform_out / "snapshot_000.hdf5").parts[0]
for number in range(1, 4):
    snap = read_snapshot(uniform_out / f"snapshot_{number:03d}.hdf5")
    a, gas = snap.header["Time"], snap.parts[0]
    order, order0 = np.argsort(gas["ParticleIDs"]), np.argsort(first["ParticleIDs"])
    speed = np.max(np.abs(gas["Velocities"]))
    moved = np.max(np.abs(gas["Coordinates"][order] - first["Coordinates"][order0]))
    cooling = np.max(np.abs(gas["InternalEnergy"] * a ** 2 / (u_begin * a_begin ** 2) - 1))
    density = np.max(np.abs(gas["Density"][order] / first["Density"][order0] - 1))
    print(f"uniform lattice at a = {a:.3f}: largest |velocity| {speed:.1e}, displacement {moved:.1e}, "
          f"u a^2 / (u a^2)_begin - 1 up to {cooling:.1e}, comoving density changed by {density:.1e}")
    checks.check(speed < 1e-12 * amplitude, f"uniform lattice, a = {a:.3f}: the gas moves ({speed:.2e})")
    checks.check(moved < 1e-12 * spacing, f"uniform lattice, a = {a:.3f}: particles moved by {moved:.2e}")
    checks.check(cooling < 1e-12, f"uniform lattice, a = {a:.3f}: u a^2 not constant ({cooling:.2e})")
    checks.check(density < 1e-12, f"uniform lattice, a = {a:.3f}: comoving density changed ({density:.2e})")
# energy.csv's e_therm is the physical sum m u: (m u)_begin (a_begin / a)^2 at every row.
energy = read_energy(uniform_out / "energy.csv")
thermal_expected = P.MEAN_DENSITY * P.BOX ** 3 * u_begin * (a_begin / energy["time"]) ** 2
thermal = np.max(np.abs(energy["e_therm"] / thermal_expected - 1))
print(f"uniform lattice: e_therm / (M u_begin (a_begin / a)^2) - 1 up to {thermal:.1e} over {len(thermal_expected)} rows")
checks.check(thermal < 1e-12 and np.all(energy["e_kin"] < 1e-30),
             f"uniform lattice: energy.csv's e_therm is not the physical thermal energy ({thermal:.2e})")

# ---------------------------------------------------------------- 3. the sound wave
# 32 x 8 x 8 lattice in a 1 x 1/4 x 1/4 box, 1% density amplitude, comoving sound speed
# c_c = 0.3 (1.3 periods in tau from a = 0.1 to 0.8); EdS tau(a) = 2 (a_i^-1/2 - a^-1/2) / H0.
nx, nyz, box_yz, xi0_k, sound = 32, 8, 0.25, 0.01, 0.3
k_wave = 2 * np.pi
cells = np.indices((nx, nyz, nyz)).reshape(3, -1).T + 0.5
q = cells * np.array([1 / nx, box_yz / nyz, box_yz / nyz])
positions = q.copy()
positions[:, 0] += xi0_k / k_wave * np.sin(k_wave * q[:, 0])
gamma = P.GAMMA
u_comoving = sound ** 2 / (gamma * (gamma - 1))  # P_c / ((gamma-1) rho_c) of the mean density
# One entropy everywhere (a pure sound wave): u ∝ rho^(gamma-1), rho / mean = 1 / (dx/dq).
compression = 1 / (1 + xi0_k * np.cos(k_wave * q[:, 0]))
P.write_gas_ics(work / "sound.hdf5", positions, np.zeros_like(q), P.MEAN_DENSITY * box_yz ** 2 / len(q),
                u_comoving / a_begin ** (3 * gamma - 3) * compression ** (gamma - 1), a_begin, [1.0, box_yz, box_yz])
sound_out = work / "sound_out"
params = write_params(work / "sound.param", P.parameters(
    work / "sound", sound_out, nx, a_begin, a_end, Physics="hydro", BoxSize=f"1 {box_yz} {box_yz}",
    TimeBetSnapshot=(a_end / a_begin) ** 0.125, MaxNumNgbDeviation=1e-3))
run([params], ranks=2)
entropy_begin = None
taus, amplitudes = [], []
for number in range(9):
    snap = read_snapshot(sound_out / f"snapshot_{number:03d}.hdf5")
    a, gas = snap.header["Time"], snap.parts[0]
    order = np.argsort(gas["ParticleIDs"])
    if entropy_begin is None:
        entropy_begin = gas["Entropy"][order]
    d = gas["Coordinates"][order, 0] - q[:, 0]
    d -= np.round(d)
    amplitudes.append(2 * np.mean(d * np.sin(k_wave * q[:, 0])) * k_wave / xi0_k)
    taus.append(2 * (a_begin ** -0.5 - a ** -0.5) / P.HUBBLE0)
    entropy = np.max(np.abs(gas["Entropy"][order] / entropy_begin - 1))
    print(f"sound wave at a = {a:.4f} (c_c k tau = {sound * k_wave * taus[-1]:.3f}): amplitude "
          f"{amplitudes[-1]:+.4f} of xi0; entropy changed by {entropy:.1e}")
    # The Hubble flow keeps every pair receding physically: no viscosity, no heating.
    checks.check(entropy < 1e-10, f"sound wave, a = {a:.4f}: entropy changed ({entropy:.2e})")
# One frequency must fit every snapshot in tau: the comoving flow is the static one in tau.
# SPH's sound speed on this lattice (cubic spline, 48 neighbours, 32 particles per
# wavelength) is 4% low: the fit gives 0.959 c_c k here, and the same ICs in a static box
# (ComovingIntegrationOn 0 for the time tau) 0.956; the largest residual is 0.0055 xi0.
taus, amplitudes = np.array(taus), np.array(amplitudes)
frequencies = np.linspace(0.8, 1.1, 3001) * sound * k_wave
residuals = [np.max(np.abs(amplitudes - np.cos(w * taus))) for w in frequencies]
best = int(np.argmin(residuals))
fitted, residual = frequencies[best] / (sound * k_wave), residuals[best]
print(f"sound wave: cos(omega tau) fits with omega = {fitted:.4f} c_c k, largest residual {residual:.4f} xi0")
checks.check(0.93 < fitted <= 1.0, f"sound wave: frequency {fitted:.4f} c_c k, not SPH's 0.96 (0.93 to 1)")
checks.check(residual < 0.02, f"sound wave: no single frequency in tau fits (residual {residual:.4f} xi0 > 0.02)")

# ---------------------------------------------------------------- 4. entropy ICs, comoving
# entropy_begin is the u run's t = 0 Entropy in ID order, and IDs are 1..N in row order.
P.write_gas_ics(work / "sound_entropy.hdf5", positions, np.zeros_like(q), P.MEAN_DENSITY * box_yz ** 2 / len(q),
                entropy_begin, a_begin, [1.0, box_yz, box_yz], flag_entropy=1)
entropy_out = work / "sound_entropy_out"
params = write_params(work / "sound_entropy.param", P.parameters(
    work / "sound_entropy", entropy_out, nx, a_begin, a_end, Physics="hydro", BoxSize=f"1 {box_yz} {box_yz}",
    TimeBetSnapshot=(a_end / a_begin) ** 0.125, MaxNumNgbDeviation=1e-3))
run([params], ranks=2)
given = read_snapshot(entropy_out / "snapshot_000.hdf5").parts[0]
checks.check(np.array_equal(given["Entropy"][np.argsort(given["ParticleIDs"])], entropy_begin),
             "comoving entropy ICs: the t = 0 Entropy is not the A given")
last_u = read_snapshot(sound_out / "snapshot_008.hdf5").parts[0]
last_a = read_snapshot(entropy_out / "snapshot_008.hdf5").parts[0]
for field in ("Coordinates", "Velocities", "InternalEnergy", "Density"):
    a_field = last_a[field][np.argsort(last_a["ParticleIDs"])]
    u_field = last_u[field][np.argsort(last_u["ParticleIDs"])]
    if field == "Coordinates":
        diff = np.max(np.abs(a_field - u_field)) / spacing
    else:
        diff = np.max(np.abs(a_field - u_field)) / np.max(np.abs(u_field))
    print(f"comoving entropy ICs at a = {a_end}: {field} differs from the u run by {diff:.1e}")
    checks.check(diff < 1e-10, f"comoving entropy ICs: {field} differs from the u run's by {diff:.2e}")
checks.finish()
