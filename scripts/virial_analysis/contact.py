"""The pressure error at a standing contact discontinuity (targets.md section 7; Price 2008,
J. Comput. Phys. 227, 10040): gas at uniform pressure P0 with a density jump, at rest. The
quantity of targets.md is the largest |P_i / P0 - 1| over all particles at t = 1 (P_i the
particles' own pressure); split here into

- "contact": the largest |P_i - P_amb| / P0 within H_i of a contact, P_amb the mean P of
  the particles between H and 2H from that contact (what the contact itself does, without
  the box-scale sound waves the relaxing initial blip launches), and
- "waves": the largest |<P> / P0 - 1| of the means over layers parallel to the contacts
  (those sound waves, plane because the ICs are).
"""
import numpy as np

from .snapshot import write_gas_ics


def _distance(coordinate, contact, period):
    d = np.abs(coordinate - contact)
    return np.minimum(d, period - d)


def pressure_errors(pressure, coordinate, support, contacts, period, p0, layers):
    """pressure, coordinate (across the contacts), support (SmoothingLength): per particle;
    contacts: their positions along `coordinate`; period: the box length along it; layers:
    how many layers of equal thickness the wave measure averages over. Returns a dict of
    max (targets.md's number), near / far (max within H of a contact / elsewhere), contact
    and waves (above)."""
    pressure, coordinate, support = (np.asarray(a, dtype=float) for a in (pressure, coordinate, support))
    error = np.abs(pressure / p0 - 1)
    near = np.zeros(len(pressure), dtype=bool)
    contact = 0.0
    for c in contacts:
        d = _distance(coordinate, c, period)
        inside, beside = d < support, (d > support) & (d < 2 * support)
        near |= inside
        if inside.any() and beside.any():  # (a contact with no particle near it adds nothing)
            contact = max(contact, np.max(np.abs(pressure[inside] - pressure[beside].mean())) / p0)
    layer = np.minimum((coordinate / period * layers).astype(int), layers - 1)
    counts = np.bincount(layer, minlength=layers)
    means = np.bincount(layer, weights=pressure / p0 - 1, minlength=layers)[counts > 0] / counts[counts > 0]
    return {"max": float(error.max()), "near": float(error[near].max(initial=0)),
            "far": float(error[~near].max(initial=0)),
            "contact": float(contact), "waves": float(np.max(np.abs(means)))}


def write_contact_1d(path, n, p0, gamma, contrast=4):
    """The standing contact of targets.md section 7 as HDF5 ICs: the periodic unit interval
    with rho = contrast on [1/4, 3/4) and 1 elsewhere, at pressure p0 and rest; equal masses
    1 / n on cell-centred lattices (n / 2 particles in the light half, contrast n / 2 in the
    dense one). Returns a one-line description."""
    light, dense = n // 2, contrast * (n // 2)
    x = np.concatenate([0.25 + (np.arange(dense) + 0.5) * 0.5 / dense,
                        (0.75 + (np.arange(light) + 0.5) * 0.5 / light) % 1.0])
    rho = np.concatenate([np.full(dense, float(contrast)), np.ones(light)])
    positions = np.zeros((len(x), 3))
    positions[:, 0] = x
    write_gas_ics(path, positions, np.zeros_like(positions), 0.5 / light, p0 / ((gamma - 1) * rho), 0.0, 1.0)
    return f"1-D standing contact: {len(x)} particles, rho {contrast} | 1, P {p0}, mass {0.5 / light:.6g}"
