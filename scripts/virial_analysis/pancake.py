"""The gas Zel'dovich pancake in an Einstein-de Sitter box (Zel'dovich 1970; Bryan et al.
1995, ApJS 100, 269; the standard comoving-hydro test of GADGET, AREPO and SWIFT): ICs,
the analytic solution before the caustic, and the comparison and figure.

One plane wave along x in a periodic box of side L, with Lagrangian (lattice) coordinate q:
    x(q, a) = q - (D(a) / D(a_c)) sin(k q) / k,  D = a in EdS,  k = 2 pi / L,
so the caustic (dx/dq = 0 at q = 0) forms at a = a_c. Before it, for cold gas (pressure
negligible against gravity) the flow is Zel'dovich's exactly:
    comoving density     rho_c(q, a) = rho_mean / (1 - (a / a_c) cos(k q))
    peculiar velocity    a dx/dt = -a^2 H (1 / a_c) sin(k q) / k = -H0 sqrt(a) sin(k q) / (k a_c)
    GADGET's snapshot velocity sqrt(a) dx/dt = -H0 sin(k q) / (k a_c), constant in time,
and gas that no viscosity touched keeps its entropy: u = u_i (rho / rho_i)^(gamma-1) with
the physical rho = rho_c / a^3, i.e. u / u_i = (a_i / a)^(3 gamma - 3) (rho_c / rho_c,i)^(gamma-1).
The pancake sits at q = 0 (wrapped to x = 0 = L). Units: G = 1, H0 = 1, L = 1; the mean
density 3 / (8 pi) is Omega0 = 1 of critical, all of it gas.

python -m virial_analysis.pancake SNAPSHOT [FIGURE] plots a snapshot against the solution.
"""
import sys

import numpy as np

from .snapshot import write_gas_ics as write_gas_ics_at

GAMMA = 5.0 / 3.0
HUBBLE0 = 1.0
BOX = 1.0
K = 2 * np.pi / BOX
MEAN_DENSITY = 3 * HUBBLE0 ** 2 / (8 * np.pi)  # Omega0 = 1 with G = 1


def lattice(n):
    """The n^3 lattice points q (cell centres) and IDs 1..n^3 in the same order."""
    spacing = BOX / n
    q = (np.indices((n, n, n)).reshape(3, -1).T + 0.5) * spacing
    return q, np.arange(1, n ** 3 + 1, dtype=np.uint64)


def solution(q_x, a, a_caustic):
    """Comoving x, comoving density and snapshot velocity (sqrt(a) dx/dt) along x of the
    gas at Lagrangian q_x, at scale factor a < a_caustic."""
    growth = a / a_caustic
    x = np.mod(q_x - growth * np.sin(K * q_x) / K, BOX)
    density = MEAN_DENSITY / (1 - growth * np.cos(K * q_x))
    velocity = -HUBBLE0 * np.sin(K * q_x) / (K * a_caustic)
    return x, density, velocity


def adiabat(q_x, a, a_begin, a_caustic, u_begin):
    """u of gas that kept its entropy since a_begin, where it had u_begin (physical)."""
    ratio = (1 - a_begin / a_caustic * np.cos(K * q_x)) / (1 - a / a_caustic * np.cos(K * q_x))
    return u_begin * (a_begin / a) ** (3 * GAMMA - 3) * ratio ** (GAMMA - 1)


def write_gas_ics(path, positions, velocities, mass, u, a_begin, box_size, flag_entropy=0):
    """GADGET HDF5 ICs of gas alone at scale factor a_begin (u physical, or the entropy A of
    the physical density with flag_entropy 1; velocities GADGET's sqrt(a) dx/dt):
    snapshot.write_gas_ics with the redshift set."""
    write_gas_ics_at(path, positions, velocities, mass, u, a_begin, box_size, redshift=1 / a_begin - 1,
                     flag_entropy=flag_entropy)


def write_ics(path, n, a_begin, a_caustic, u_begin, perturbed=True):
    """Gas only, on an n^3 lattice displaced by the Zel'dovich solution at a_begin (or left
    uniform and at rest when not `perturbed`), with uniform physical u = u_begin."""
    q, ids = lattice(n)
    pos = q.copy()
    vel = np.zeros_like(q)
    if perturbed:
        pos[:, 0], _, vel[:, 0] = solution(q[:, 0], a_begin, a_caustic)
    write_gas_ics(path, pos, vel, MEAN_DENSITY * BOX ** 3 / n ** 3, u_begin, a_begin, BOX)
    return q, ids


def parameters(ic, out, n, a_begin, a_end, **overrides):
    """The run's parameter dict (harness.write_params format): EdS, TreePM, gas only."""
    spacing = BOX / n
    values = {
        "InitCondFile": ic, "OutputDir": out, "TimeBegin": a_begin, "TimeMax": a_end,
        "ComovingIntegrationOn": 1, "Omega0": 1, "OmegaLambda": 0, "Hubble": HUBBLE0, "HubbleParam": 1,
        "BoxSize": BOX, "PeriodicBoundariesOn": 1, "PMGrid": 2 * n, "Physics": "gravity hydro",
        "GravityConstantInternal": 1, "AdiabaticIndex": GAMMA,
        "SofteningComovingClass0": 0.05 * spacing, "SofteningMaxPhysClass0": 0.05 * spacing,
        "SofteningClassOfPartType0": 0, "MaxSizeTimestep": 0.05, "TimeBetSnapshot": 2,
        "DesNumNgb": 48, "TypeOfOpeningCriterion": 1, "ErrTolForceAcc": 0.02,
    }
    values.update(overrides)
    return values


def never_converging(q_x, a, a_caustic):
    """Whether the gas at q_x has expanded physically along x at every time up to a: the
    physical separation of neighbours, a dx/dq = a (1 - (a / a_c) cos k q), grows while
    1 - 2 (a / a_c) cos(k q) > 0 (EdS), so no pair there ever approached and no artificial
    viscosity acted (it acts on approaching pairs, Hubble flow included)."""
    return 1 - 2 * (a / a_caustic) * np.cos(K * q_x) > 0


def compare(snapshot, n, a_begin, a_caustic, u_begin):
    """Per particle (sorted by ID): q_x, measured and analytic x offset, density, snapshot
    velocity and u, from a snapshot of the run of write_ics(n, ...)."""
    from .snapshot import read_snapshot

    snap = read_snapshot(snapshot) if isinstance(snapshot, (str, bytes)) or hasattr(snapshot, "__fspath__") else snapshot
    gas = snap.parts[0]
    order = np.argsort(gas["ParticleIDs"])
    q, _ = lattice(n)
    a = snap.header["Time"]
    x, density, velocity = solution(q[:, 0], a, a_caustic)
    dx = np.asarray(gas["Coordinates"])[order, 0] - x
    dx -= BOX * np.round(dx / BOX)
    return {
        "a": a, "q": q[:, 0], "x": x, "position_error": dx,
        "density": np.asarray(gas["Density"])[order], "density_exact": density,
        "velocity": np.asarray(gas["Velocities"])[order, 0], "velocity_exact": velocity,
        "u": np.asarray(gas["InternalEnergy"])[order], "u_exact": adiabat(q[:, 0], a, a_begin, a_caustic, u_begin),
        "entropy": np.asarray(gas["Entropy"])[order], "support": np.asarray(gas["SmoothingLength"])[order],
        "across": np.max(np.abs(np.asarray(gas["Coordinates"])[order, 1:] - q[:, 1:])),
    }


def plot(c, path, title=""):
    """Density, velocity and u against x: particles and the analytic solution."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.mod(c["x"] + 0.5 * BOX, BOX) - 0.5 * BOX  # the pancake at the centre of the plot
    order = np.argsort(x)
    fig, axes = plt.subplots(3, 1, figsize=(6, 8), sharex=True)
    panels = [("density", "comoving density / mean", MEAN_DENSITY), ("velocity", r"$\sqrt{a}\,dx/dt$", 1.0),
              ("u", "u (physical)", 1.0)]
    for ax, (name, label, scale) in zip(axes, panels):
        ax.plot(x, c[name] / scale, ".", ms=1.5, color="C0", label="virial (particles)")
        ax.plot(x[order], c[name + "_exact"][order] / scale, "-", color="k", lw=1, label="Zel'dovich / adiabat")
        ax.set_ylabel(label)
    axes[2].set_yscale("log")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("comoving x (pancake at 0)")
    axes[0].set_title(title or f"gas Zel'dovich pancake at a = {c['a']:.3g}")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    """Runs the pancake (the regression test's setup, any n) and plots its last snapshot."""
    import argparse
    import subprocess
    import tempfile
    from pathlib import Path

    from .launch import mpirun_command

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--virial", default=str(Path(__file__).resolve().parents[2] / "build" / "virial"))
    parser.add_argument("--n", type=int, default=32, help="lattice points per side")
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--a-begin", type=float, default=0.1)
    parser.add_argument("--a-end", type=float, default=0.8)
    parser.add_argument("--a-caustic", type=float, default=1.0)
    parser.add_argument("--u-begin", type=float, default=1e-7, help="initial physical u (cold gas)")
    parser.add_argument("-o", "--output", default="pancake.png")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="virial_pancake_"))
    write_ics(work / "pancake.hdf5", args.n, args.a_begin, args.a_caustic, args.u_begin)
    values = parameters(work / "pancake", work / "out", args.n, args.a_begin, args.a_end,
                        TimeBetSnapshot=args.a_end / args.a_begin)
    (work / "pancake.param").write_text("".join(f"{k:28s} {v}\n" for k, v in values.items()))
    subprocess.run(mpirun_command(args.ranks) + [args.virial, str(work / "pancake.param")], check=True,
                   stdout=subprocess.DEVNULL)
    result = compare(work / "out" / "snapshot_001.hdf5", args.n, args.a_begin, args.a_caustic, args.u_begin)
    plot(result, args.output, f"gas Zel'dovich pancake, {args.n}$^3$ particles, a = {result['a']:.3g} "
                              f"(caustic at {args.a_caustic:g})")
    print(f"{args.output}: a = {result['a']:.4g}, work files in {work}")


if __name__ == "__main__":
    main()
