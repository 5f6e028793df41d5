"""Synthetic GADGET-4-layout HDF5 snapshots for the tests (written with h5py).

The layout is the one INTERFACE.md promises for virial's snapshots: /Header with the
GADGET-4 attributes plus Redshift, Omega0, OmegaLambda, HubbleParam; /Parameters with
the run's parameters; /PartTypeT groups.
"""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

NTYPES = 6


def make_particles(n_per_type: dict, box=(2.0, 0.25, 0.25), float_type=np.float32, id_type=np.uint64, seed=1):
    """{type: {dataset: array}} with random but reproducible values (gas gets SPH fields)."""
    rng = np.random.default_rng(seed)
    box = np.broadcast_to(np.asarray(box, dtype=np.float64), (3,))
    parts = {}
    next_id = 0
    for ptype, n in sorted(n_per_type.items()):
        ids = np.arange(next_id, next_id + n, dtype=id_type)
        next_id += n
        data = {
            "Coordinates": (rng.random((n, 3)) * box).astype(float_type),
            "Velocities": rng.normal(size=(n, 3)).astype(float_type),
            "ParticleIDs": rng.permutation(ids),  # not in ID order, as after domain decomposition
            "Masses": (rng.uniform(0.5, 1.5, n) * 1e-3).astype(float_type),
        }
        if ptype == 0:
            density = rng.uniform(0.1, 1.0, n).astype(float_type)
            energy = rng.uniform(1.0, 2.0, n).astype(float_type)
            pressure = (2.0 / 3.0 * density * energy).astype(float_type)
            data.update(
                InternalEnergy=energy,
                Density=density,
                SmoothingLength=rng.uniform(0.05, 0.1, n).astype(float_type),
                Pressure=pressure,
                Entropy=(pressure / density ** (5.0 / 3.0)).astype(float_type),
            )
        parts[ptype] = data
    return parts


def default_parameters(box=(2.0, 0.25, 0.25)):
    box = np.asarray(box, dtype=np.float64)
    return {
        "InitCondFile": "ic", "OutputDir": "out", "SnapshotFileBase": "snapshot",
        "TimeBegin": 0.0, "TimeMax": 0.02, "BoxSize": box if box.size > 1 else float(box),
        "MaxSizeTimestep": 0.01, "TimeBetSnapshot": 0.01, "Physics": "hydro",
        "NumFilesPerSnapshot": 1, "ComovingIntegrationOn": 0,
        "Omega0": 0.0, "OmegaLambda": 0.0, "HubbleParam": 1.0,
        "UnitLength_in_cm": 3.085678e21, "UnitMass_in_g": 1.989e43, "UnitVelocity_in_cm_per_s": 1e5,
    }


def write_snapshot(path, parts, *, time=0.02, box=2.0, num_files=1, mass_table=None,
                   parameters=None, header_extra=None, split=None):
    """Write ``parts`` as a GADGET-4 snapshot; return the list of files written.

    num_files > 1 writes path's stem + '.K.hdf5' (path must then name the stem, e.g.
    ``snapdir_005/snapshot_005``); ``split`` gives the per-file particle counts per type
    ({type: [n0, n1, ...]}), else an even split.  mass_table[T] != 0 leaves out
    PartTypeT/Masses, as GADGET does.  box: scalar (cube) or 3 values.
    """
    path = Path(path)
    mass_table = np.zeros(NTYPES) if mass_table is None else np.asarray(mass_table, dtype=np.float64)
    totals = np.zeros(NTYPES, dtype=np.uint64)
    for ptype, data in parts.items():
        totals[ptype] = len(data["ParticleIDs"])
    if split is None:
        split = {t: [len(p) for p in np.array_split(np.arange(int(totals[t])), num_files)] for t in parts}
    if num_files == 1:
        files = [path]
    else:
        files = [path.with_name(f"{path.name}.{k}.hdf5") for k in range(num_files)]
    files[0].parent.mkdir(parents=True, exist_ok=True)
    parameters = default_parameters(box) if parameters is None else parameters
    offsets = {t: 0 for t in parts}
    for k, filename in enumerate(files):
        this_file = np.zeros(NTYPES, dtype=np.uint64)
        for t in parts:
            this_file[t] = split[t][k]
        with h5py.File(filename, "w") as f:
            header = f.create_group("Header")
            header.attrs["NumPart_ThisFile"] = this_file
            header.attrs["NumPart_Total"] = totals
            header.attrs["NumPart_Total_HighWord"] = np.zeros(NTYPES, dtype=np.uint64)
            header.attrs["MassTable"] = mass_table
            header.attrs["Time"] = float(time)
            header.attrs["Redshift"] = 0.0
            header.attrs["BoxSize"] = box if np.ndim(box) == 0 else np.asarray(box, dtype=np.float64)
            header.attrs["NumFilesPerSnapshot"] = np.int32(num_files)
            header.attrs["Omega0"] = 0.0
            header.attrs["OmegaLambda"] = 0.0
            header.attrs["HubbleParam"] = 1.0
            header.attrs["Flag_Entropy_ICs"] = np.int32(0)
            for key, value in (header_extra or {}).items():
                header.attrs[key] = value
            group = f.create_group("Parameters")
            for key, value in parameters.items():
                group.attrs[key] = value
            for t, data in sorted(parts.items()):
                n = int(this_file[t])
                if n == 0:
                    continue  # GADGET-4 writes no group for a type absent from this file
                g = f.create_group(f"PartType{t}")
                start = offsets[t]
                for name, array in data.items():
                    if name == "Masses" and mass_table[t] != 0.0:
                        continue
                    g.create_dataset(name, data=array[start:start + n])
                offsets[t] += n
    return files
