"""Restarts continue exactly with hydro and both physics modules: a 2-D step in u (`virial
ics conduction --dims 2 --n 32 --u 1 --amplitude 3 --shape step`: u 1 | 4 at uniform
density, so the hot gas takes half the cold gas's steps and expands into it) run with
pressure-entropy SPH, `Physics hydro conduction mixing` (constant diffusivity; Price's
switch, so alpha_u evolves per particle), to t = 0.3 on 2 and 3 ranks, with individual steps
(28 of its 64 steps move part of the particles). A `stop` file put in OutputDir before
each start stops the run at its first check, after one step; two such stops and a final
continuation (RESTARTFLAG 1) must write snapshots and energy.csv (with the modules'
e_conduction and e_mixing columns) identical byte for byte to the run that was never
stopped. test_restart covers the stop mechanisms themselves."""
import filecmp
import os

from harness import Checks, run, write_params

checks = Checks("restart_physics")
work = checks.work
run(["ics", "conduction", "--dims", 2, "--n", 32, "--u", 1, "--amplitude", 3, "--shape", "step",
     "-o", work / "step.hdf5"])
outputs = [f"snapshot_{k:03d}.hdf5" for k in range(4)] + ["energy.csv"]


def setup(name):
    """A run folder with the ICs and a parameter file of relative paths, so that runs in
    different folders write identical /Parameters."""
    folder = work / name
    folder.mkdir()
    os.link(work / "step.hdf5", folder / "step.hdf5")
    write_params(folder / "run.param", {
        "InitCondFile": "step", "OutputDir": "out", "TimeBegin": 0, "TimeMax": 0.3, "TimeBetSnapshot": 0.1,
        "TimeBetStatistics": 0.01, "BoxSize": 1, "NumDimensions": 2, "MaxSizeTimestep": 0.05,
        "Physics": "hydro conduction mixing", "SphFormulation": "pressure-entropy", "MixingSwitch": "price",
        "ConductionDiffusivity": 1e-3, "DesNumNgb": 36, "SphKernel": "wendland2"})
    return folder


for ranks in (2, 3):
    reference = setup(f"reference_np{ranks}")
    run(["run.param"], ranks=ranks, cwd=reference)
    stopped = setup(f"stopped_np{ranks}")
    for attempt, restart in enumerate((False, True)):
        (stopped / "out").mkdir(exist_ok=True)
        (stopped / "out" / "stop").write_text("")
        proc = run(["run.param"] + (["1"] if restart else []), ranks=ranks, cwd=stopped)
        checks.check("restart files written" in proc.stdout,
                     f"np{ranks}, stop {attempt + 1}: no restart files:\n{proc.stdout[-1500:]}")
        checks.check(not (stopped / "out" / outputs[-2]).exists(), f"np{ranks}, stop {attempt + 1}: the run finished")
    run(["run.param", "1"], ranks=ranks, cwd=stopped)
    for name in outputs:
        a, b = reference / "out" / name, stopped / "out" / name
        if checks.check(b.exists(), f"np{ranks}: {name} missing after the restarts"):
            checks.check(filecmp.cmp(a, b, shallow=False), f"np{ranks}: {name} differs from the uninterrupted run")
    print(f"np{ranks}: two stops and restarts, {len(outputs)} outputs compared byte for byte")
checks.finish()
