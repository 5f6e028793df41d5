"""A Plummer sphere (G = M = a = 1, shared/bench/make_plummer.py) under self-gravity on 1,
2 and 3 ranks for one time unit with individual timesteps and the relative opening
criterion: total energy conserved to 1e-3, the virial ratio 2K/W stays near -1, and
after a short run (t = 0.1) 2 and 3 ranks agree with 1 rank to 1e-6 (INTERFACE.md)."""
import subprocess
import sys
from pathlib import Path

import numpy as np

from harness import REPO, Checks, by_id, read_energy, read_snapshot, run, write_params

checks = Checks("gravity_plummer")
work = checks.work
bench = REPO.parent / "shared" / "bench"
if (bench / "make_plummer.py").exists():
    subprocess.run([sys.executable, str(bench / "make_plummer.py"), "5000"], cwd=work, check=True, capture_output=True)
    ic = work / "plummer_5000_gadget"
else:  # CI has shared/ beside the repo; a bare clone samples its own sphere the same way
    import h5py
    rng = np.random.default_rng(1)
    n = 5000
    r = 1.0 / np.sqrt(rng.uniform(0, 1, n) ** (-2.0 / 3.0) - 1.0)
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    pos = r[:, None] * direction + 50.0
    vel = rng.normal(size=(n, 3)) * np.sqrt(1.0 / (6.0 * np.sqrt(1 + r * r)))[:, None]
    with h5py.File(work / "plummer.hdf5", "w") as f:
        h = f.create_group("Header")
        h.attrs["NumPart_ThisFile"] = np.array([0, n, 0, 0, 0, 0], dtype=np.uint64)
        h.attrs["NumPart_Total"] = h.attrs["NumPart_ThisFile"]
        h.attrs["MassTable"] = np.zeros(6)
        h.attrs["Time"] = 0.0
        h.attrs["BoxSize"] = 100.0
        g = f.create_group("PartType1")
        g["Coordinates"], g["Velocities"] = pos, vel
        g["Masses"], g["ParticleIDs"] = np.full(n, 1.0 / n), np.arange(1, n + 1, dtype=np.uint64)
    ic = work / "plummer"
results = {}
for ranks in (1, 2, 3):
    out = work / f"out_np{ranks}"
    params = write_params(work / f"p{ranks}.param", {
        "InitCondFile": ic, "OutputDir": out, "TimeBegin": 0, "TimeMax": 1, "BoxSize": 100,
        "PeriodicBoundariesOn": 0, "MaxSizeTimestep": 0.05, "TimeBetSnapshot": 0.1, "TimeBetStatistics": 0.1,
        "Physics": "gravity", "GravityConstantInternal": 1, "SofteningComovingClass0": 0.05,
        "SofteningMaxPhysClass0": 0.05, "TypeOfOpeningCriterion": 1, "ErrTolForceAcc": 0.005,
        "ErrTolIntAccuracy": 0.025})
    run([params], ranks=ranks)
    energy = read_energy(out / "energy.csv")
    drift = np.max(np.abs(energy["e_total"] / energy["e_total"][0] - 1))
    ratio = 2 * energy["e_kin"] / energy["e_pot"]
    print(f"np{ranks}: max |dE/E| = {drift:.2e}, 2K/W from {ratio[0]:.3f} to {ratio[-1]:.3f}")
    checks.check(drift < 1e-3, f"np{ranks}: energy changed by {drift:.2e}")
    checks.check(np.all(np.abs(ratio + 1) < 0.1), f"np{ranks}: virial ratio left [-1.1, -0.9]: {ratio}")
    results[ranks] = by_id(read_snapshot(out / "snapshot_001.hdf5"))[1]  # t = 0.1: a short run
for ranks in (2, 3):
    for field in ("Coordinates", "Velocities"):
        diff = np.max(np.abs(results[ranks][field] - results[1][field])) / np.max(np.abs(results[1][field] - 50 * (field == "Coordinates")))
        print(f"{field}: {ranks} ranks differ from 1 rank by {diff:.2e} (relative) at t = 0.1")
        checks.check(diff < 1e-6, f"{field}: {ranks} ranks differ from 1 rank by {diff:.2e}")
checks.finish()
