"""A run killed while it writes a snapshot leaves no file under the final name: the
snapshots before it are complete and readable, the cut one exists only as a temporary
(single file, and a multi-file snapdir)."""
from harness import Checks, free_streaming_params, make_cloud, read_snapshot, run, write_params

checks = Checks("crash_safety")
work = checks.work
make_cloud(work / "cloud.hdf5", n=3000)
for files, ranks in ((1, 2), (2, 2), (1, 3)):
    out = work / f"out_f{files}_np{ranks}"
    params = write_params(work / f"f{files}_np{ranks}.param",
                          free_streaming_params(work / "cloud", out, NumFilesPerSnapshot=files))
    proc = run([params], ranks=ranks, check=False, env={"VIRIAL_FAULT_KILL_DURING_SNAPSHOT": "2"}, timeout=120)
    checks.check(proc.returncode != 0, f"f{files} np{ranks}: the killed run exited 0")
    name = (lambda k: f"snapshot_{k:03d}.hdf5") if files == 1 else (lambda k: f"snapdir_{k:03d}")
    for k in (0, 1):
        path = out / name(k)
        if checks.check(path.exists(), f"{path} missing"):
            snap = read_snapshot(path)
            checks.check(sum(len(p["ParticleIDs"]) for p in snap.parts.values()) == 3000, f"{path}: incomplete")
    checks.check(not (out / name(2)).exists(), f"f{files} np{ranks}: a cut snapshot sits under its final name")
    checks.check((out / (name(2) + ".tmp")).exists(), f"f{files} np{ranks}: the kill did not happen during the write")
checks.finish()
