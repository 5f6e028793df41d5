"""A blast with a pressure jump of 1e6 into cold gas, with individual timesteps: with the
timestep limiter (Saitoh & Makino 2009, with wake-ups) the run has no NaN, density and
entropy stay positive and total energy is conserved to 1e-2; without it the same run
loses energy conservation (more than 1e-2), which shows the limiter is what saves it."""
import numpy as np

from harness import Checks, read_energy, read_snapshot, run, write_params

checks = Checks("blast")
work = checks.work
run(["ics", "blast", "--n", 24, "--pressure-ratio", 1e6, "-o", work / "blast.hdf5"])
drift = {}
for limiter in (1, 0):
    out = work / f"out_limiter{limiter}"
    params = write_params(work / f"blast{limiter}.param", {
        "InitCondFile": work / "blast", "OutputDir": out, "TimeBegin": 0, "TimeMax": 0.1, "BoxSize": 1,
        "MaxSizeTimestep": 0.1, "TimeBetSnapshot": 0.05, "TimeBetStatistics": 0.005, "Physics": "hydro",
        "CourantFac": 0.1, "TimestepLimiter": limiter,
    })
    proc = run([params], ranks=2, check=False)
    if limiter == 1:
        if not checks.check(proc.returncode == 0, f"with the limiter the run failed:\n{proc.stderr[-2000:]}"):
            continue
        for k in range(3):
            gas = read_snapshot(out / f"snapshot_{k:03d}.hdf5").gas
            for field in ("Density", "Entropy", "Pressure"):
                values = gas[field]
                checks.check(np.all(np.isfinite(values)) and np.all(values > 0),
                             f"snapshot {k}: {field} not finite and positive (min {values.min()})")
    if proc.returncode != 0:
        drift[limiter] = float("inf")  # without the limiter a crash is an allowed outcome
        continue
    energy = read_energy(out / "energy.csv")
    drift[limiter] = float(np.max(np.abs(energy["e_total"] / energy["e_total"][0] - 1)))
    steps = int(energy["step"][-1])
    print(f"limiter {limiter}: {steps} steps, max |dE/E| = {drift[limiter]:.3e}")
checks.check(drift.get(1, 1) < 1e-2, f"with the limiter: |dE/E| = {drift.get(1)}")
checks.check(drift.get(0, 0) > 1e-2, f"without the limiter the energy error {drift.get(0)} is within 1e-2: "
                                     "the test no longer shows what the limiter does")
checks.finish()
