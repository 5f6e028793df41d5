"""Free streaming (Physics empty) on 1, 2 and 3 ranks: positions follow x0 + v t exactly
(wrapped in the periodic box, unwrapped with open boundaries), velocities and energies
stay as they were, snapshots and energy.csv come on schedule, single- and multi-file
snapshots hold the same particles, and every rank count writes the same arrays."""
from pathlib import Path

import numpy as np

from harness import (Checks, by_id, free_streaming_params, make_cloud, read_energy, read_snapshot,
                     read_timings, run, write_params)

checks = Checks("free_streaming")
work = checks.work
ic = make_cloud(work / "cloud.hdf5", n=4000)
initial = by_id(read_snapshot(ic))
times = [0.0, 0.25, 0.5, 0.75, 1.0]

results = {}
for periodic in (1, 0):
    for ranks in (1, 2, 3):
        for files in sorted({1, min(2, ranks)}):
            out = work / f"out_p{periodic}_np{ranks}_f{files}"
            params = write_params(work / f"p{periodic}_{ranks}_{files}.param",
                                  free_streaming_params(work / "cloud", out, PeriodicBoundariesOn=periodic,
                                                        NumFilesPerSnapshot=files))
            run([params], ranks=ranks)
            for k, t in enumerate(times):
                name = out / (f"snapshot_{k:03d}.hdf5" if files == 1 else f"snapdir_{k:03d}")
                if not checks.check(name.exists(), f"{name} missing"):
                    continue
                snap = read_snapshot(name)
                checks.check(abs(snap.time - t) < 1e-12, f"{name}: Time {snap.time} != {t}")
                parts = by_id(snap)
                results[(periodic, ranks, files, k)] = parts
                for ptype, fields in initial.items():
                    x0, v = fields["Coordinates"], fields["Velocities"]
                    expected = x0 + v * t
                    if periodic:
                        expected = np.mod(expected, 1.0)
                    got = parts[ptype]["Coordinates"]
                    diff = np.abs(got - expected)
                    if periodic:
                        diff = np.minimum(diff, 1.0 - diff)  # a point at the wrap may sit at 0 or 1
                    checks.check(diff.max() < 1e-12, f"{name} type {ptype}: max |x - (x0 + v t)| = {diff.max():.3g}")
                    checks.check(np.array_equal(parts[ptype]["Velocities"], v), f"{name} type {ptype}: velocities changed")
                    checks.check(np.array_equal(parts[ptype]["ParticleIDs"], fields["ParticleIDs"]),
                                 f"{name} type {ptype}: IDs differ from the ICs")
            energy = read_energy(out / "energy.csv")
            e0 = energy["e_total"][0]
            checks.check(np.allclose(energy["e_total"], e0, rtol=1e-13, atol=0),
                         f"{out}: e_total drifts: {energy['e_total'].min()} .. {energy['e_total'].max()}")
            checks.check(abs(energy["time"][0]) < 1e-15 and abs(energy["time"][-1] - 1.0) < 1e-12,
                         f"{out}: energy.csv spans {energy['time'][0]} .. {energy['time'][-1]}")
            timings = read_timings(out / "timings.csv")
            checks.check(len(timings["step"]) == len(set(timings["step"])) and timings["step"][-1] == len(timings["step"]),
                         f"{out}: timings.csv does not have one row per step")

# The same arrays, bit for bit, whatever the rank count and file count.
for periodic in (1, 0):
    for k in range(len(times)):
        reference = results.get((periodic, 1, 1, k))
        for key, parts in results.items():
            if key[0] != periodic or key[3] != k or reference is None:
                continue
            for ptype in reference:
                for field in ("Coordinates", "Velocities", "Masses", "InternalEnergy"):
                    if field in reference[ptype]:
                        checks.check(np.array_equal(parts[ptype][field], reference[ptype][field]),
                                     f"{key}: type {ptype} {field} differs from the 1-rank run")

# An output list instead of a regular interval.
(work / "outputs.txt").write_text("% times\n0.1\n0.35\n\n0.8\n")
out = work / "out_list"
params = write_params(work / "list.param", {**free_streaming_params(work / "cloud", out), "OutputListOn": 1,
                                           "OutputListFilename": work / "outputs.txt"})
del_key = Path(params).read_text().replace("TimeBetSnapshot", "% TimeBetSnapshot")
Path(params).write_text(del_key)
run([params], ranks=2)
for k, t in enumerate([0.1, 0.35, 0.8, 1.0]):
    name = out / f"snapshot_{k:03d}.hdf5"
    if checks.check(name.exists(), f"output list: {name} missing"):
        checks.check(abs(read_snapshot(name).time - t) < 1e-12, f"output list: {name} not at t = {t}")
checks.check(not (out / "snapshot_004.hdf5").exists(), "output list: an extra snapshot was written")
checks.finish()
