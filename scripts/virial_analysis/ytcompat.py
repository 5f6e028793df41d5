"""Open virial snapshots with yt, working around two limits of yt's GADGET HDF5 frontend.

yt (checked with 4.4) reads GADGET-4-layout files with plain ``yt.load(path)``, but

* it takes a cubic box from a scalar Header ``BoxSize`` only: a 3-value BoxSize (in
  /Header, or in /Parameters, whose attributes yt merges over the Header's) makes
  ``yt.load`` fail with "truth value of an array ... is ambiguous".  Passing
  ``bounding_box`` avoids that code path.
* it ignores the run's units: without ``unit_base`` it assumes 1 kpc, 1e10 Msun and
  1 km/s with its own constants (1e10 Msun = 1.98841586e43 g, not GADGET's 1.989e43),
  so cgs values are off by 3e-4 in mass.  The units in /Parameters are passed on.

``yt_load`` does both; values in code units are what the file holds either way.
"""
from __future__ import annotations

import h5py
import numpy as np

from .snapshot import GADGET_DEFAULT_UNITS, snapshot_files

__all__ = ["yt_load", "yt_load_arguments"]


def yt_load_arguments(path) -> tuple[str, dict]:
    """(file to hand to yt.load, keyword arguments) for the snapshot at ``path``."""
    first = snapshot_files(path)[0]
    with h5py.File(first, "r") as f:
        header_box = np.atleast_1d(np.asarray(f["Header"].attrs["BoxSize"], dtype=np.float64))
        parameters = dict(f["Parameters"].attrs) if "Parameters" in f else {}
    kwargs = {"unit_base": {key: float(np.atleast_1d(parameters.get(key, default))[0])
                            for key, default in GADGET_DEFAULT_UNITS.items()}}
    parameter_box = np.atleast_1d(np.asarray(parameters.get("BoxSize", 0.0), dtype=np.float64))
    if header_box.size > 1 or parameter_box.size > 1:
        # the 3 side lengths, from whichever group holds them (the Header first)
        box = header_box if header_box.size == 3 else np.broadcast_to(
            parameter_box if parameter_box.size == 3 else header_box, (3,))
        kwargs["bounding_box"] = [[0.0, 0.0, 0.0], box.tolist()]
    return str(first), kwargs


def yt_load(path, **kwargs):
    """yt.load the snapshot with its own units and, for an elongated box, its bounding box."""
    import yt  # imported here: yt is optional and slow to import

    filename, defaults = yt_load_arguments(path)
    defaults.update(kwargs)
    return yt.load(filename, **defaults)
