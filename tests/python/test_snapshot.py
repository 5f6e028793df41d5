"""read_snapshot / find_snapshots on synthetic GADGET-4-layout files."""
import h5py
import numpy as np
import pytest

from gadget_files import make_particles, write_snapshot
from virial_analysis import find_snapshots, read_snapshot
from virial_analysis.snapshot import GADGET_DEFAULT_UNITS, snapshot_files


def assert_parts_identical(actual, expected):
    assert sorted(actual) == sorted(expected)
    for ptype in expected:
        assert sorted(actual[ptype]) == sorted(expected[ptype])
        for name, array in expected[ptype].items():
            got = actual[ptype][name]
            assert got.dtype == array.dtype, (ptype, name)
            np.testing.assert_array_equal(got, array, err_msg=f"PartType{ptype}/{name}")


@pytest.mark.parametrize("float_type, id_type", [(np.float32, np.uint32), (np.float64, np.uint64)])
def test_single_file_identical(tmp_path, float_type, id_type):
    parts = make_particles({0: 50, 1: 20}, float_type=float_type, id_type=id_type)
    path = write_snapshot(tmp_path / "snapshot_003.hdf5", parts, time=0.125, box=2.0)[0]
    snap = read_snapshot(path)
    assert_parts_identical(snap.parts, parts)
    assert snap.gas is snap.parts[0]
    assert snap.time == 0.125 and isinstance(snap.time, float)
    np.testing.assert_array_equal(snap.npart, [50, 20, 0, 0, 0, 0])
    assert snap.files == [path]


def test_header_values_are_python_or_numpy(tmp_path):
    parts = make_particles({0: 10})
    path = write_snapshot(tmp_path / "s.hdf5", parts, time=0.5, box=2.0,
                          header_extra={"Code": np.bytes_("virial"), "TimeOneElement": np.array([0.5])})[0]
    header = read_snapshot(path).header
    assert type(header["Time"]) is float and header["Time"] == 0.5
    assert type(header["NumFilesPerSnapshot"]) is int
    assert type(header["Flag_Entropy_ICs"]) is int
    assert header["Code"] == "virial"
    assert header["TimeOneElement"] == 0.5  # 1-element arrays become scalars
    assert isinstance(header["NumPart_Total"], np.ndarray) and header["NumPart_Total"].shape == (6,)
    assert isinstance(header["MassTable"], np.ndarray)


def test_parameters_and_units(tmp_path):
    parts = make_particles({0: 10})
    params = {"UnitLength_in_cm": 1.0, "UnitMass_in_g": 2.0, "UnitVelocity_in_cm_per_s": 4.0,
              "Physics": "hydro", "TimeMax": 0.02, "BoxSize": np.array([2.0, 0.25, 0.25])}
    snap = read_snapshot(write_snapshot(tmp_path / "s.hdf5", parts, parameters=params)[0])
    assert snap.parameters["Physics"] == "hydro"
    assert type(snap.parameters["TimeMax"]) is float
    np.testing.assert_array_equal(snap.parameters["BoxSize"], [2.0, 0.25, 0.25])
    assert snap.units == {"length_cm": 1.0, "mass_g": 2.0, "velocity_cm_per_s": 4.0, "time_s": 0.25}


def test_default_units_without_parameters(tmp_path):
    path = write_snapshot(tmp_path / "ic.hdf5", make_particles({0: 5}), parameters={})[0]
    with h5py.File(path, "a") as f:
        del f["Parameters"]  # IC files have no /Parameters
    snap = read_snapshot(path)
    assert snap.parameters == {}
    units = snap.units
    assert units["length_cm"] == GADGET_DEFAULT_UNITS["UnitLength_in_cm"] == 3.085678e21
    assert units["mass_g"] == 1.989e43 and units["velocity_cm_per_s"] == 1e5
    assert units["time_s"] == pytest.approx(3.085678e16)


@pytest.mark.parametrize("box, expected", [(2.0, [2.0, 2.0, 2.0]), ([2.0, 0.25, 0.5], [2.0, 0.25, 0.5]),
                                           (0.0, [0.0, 0.0, 0.0])])
def test_boxsize_always_three_values(tmp_path, box, expected):
    snap = read_snapshot(write_snapshot(tmp_path / "s.hdf5", make_particles({0: 5}), box=box)[0])
    assert snap.boxsize.shape == (3,) and snap.boxsize.dtype == np.float64
    np.testing.assert_array_equal(snap.boxsize, expected)


def test_mass_table_fills_masses(tmp_path):
    parts = make_particles({0: 12, 1: 30})
    path = write_snapshot(tmp_path / "s.hdf5", parts, mass_table=[0, 3.5e-3, 0, 0, 0, 0])[0]
    with h5py.File(path, "r") as f:
        assert "Masses" not in f["PartType1"] and "Masses" in f["PartType0"]
    snap = read_snapshot(path)
    np.testing.assert_array_equal(snap.parts[1]["Masses"], np.full(30, 3.5e-3))
    np.testing.assert_array_equal(snap.parts[0]["Masses"], parts[0]["Masses"])


@pytest.fixture
def multifile_set(tmp_path):
    """snapdir_005 with 3 files; file 1 holds no type-1 particles (so has no PartType1)."""
    parts = make_particles({0: 40, 1: 9}, float_type=np.float64)
    files = write_snapshot(tmp_path / "snapdir_005" / "snapshot_005", parts, num_files=3,
                           split={0: [10, 20, 10], 1: [5, 0, 4]})
    return tmp_path, parts, files


def test_multifile_concatenates_in_file_order(multifile_set):
    root, parts, files = multifile_set
    with h5py.File(files[1], "r") as f:
        assert "PartType1" not in f
    for path in (files[0], files[2], root / "snapdir_005", root / "snapshot_005", root / "snapdir_005" / "snapshot_005"):
        snap = read_snapshot(path)
        assert snap.files == files, path
        assert_parts_identical(snap.parts, parts)
        np.testing.assert_array_equal(snap.header["NumPart_ThisFile"], [40, 9, 0, 0, 0, 0])


def test_multifile_missing_file_is_an_error(multifile_set):
    root, _, files = multifile_set
    files[2].unlink()
    with pytest.raises(FileNotFoundError, match=r"snapshot_005\.2\.hdf5"):
        read_snapshot(files[0])


def test_counts_must_match_total(tmp_path):
    path = write_snapshot(tmp_path / "s.hdf5", make_particles({0: 8}))[0]
    with h5py.File(path, "a") as f:
        f["Header"].attrs["NumPart_Total"] = np.array([9, 0, 0, 0, 0, 0], dtype=np.uint64)
    with pytest.raises(ValueError, match="NumPart_Total"):
        read_snapshot(path)


def test_high_word_counts(tmp_path):
    path = write_snapshot(tmp_path / "s.hdf5", make_particles({0: 8}))[0]
    with h5py.File(path, "a") as f:
        f["Header"].attrs["NumPart_Total_HighWord"] = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint64)
    with pytest.raises(ValueError, match=str((1 << 32) + 8)):
        read_snapshot(path)


def test_missing_snapshot_names_candidates(tmp_path):
    with pytest.raises(FileNotFoundError, match="snapshot_007"):
        read_snapshot(tmp_path / "snapshot_007")


def test_base_name_resolves_single_file(tmp_path):
    path = write_snapshot(tmp_path / "snapshot_001.hdf5", make_particles({0: 4}))[0]
    assert snapshot_files(tmp_path / "snapshot_001") == [path]


def test_find_snapshots(tmp_path):
    parts = make_particles({0: 6})
    write_snapshot(tmp_path / "snapshot_010.hdf5", parts)
    write_snapshot(tmp_path / "snapshot_002.hdf5", parts)
    write_snapshot(tmp_path / "snapdir_003" / "snapshot_003", parts, num_files=2)
    write_snapshot(tmp_path / "snapshot_1000.hdf5", parts)
    write_snapshot(tmp_path / "other_000.hdf5", parts)
    # not snapshots: a file being written, yt's smoothing-length side file, a restart dir
    (tmp_path / "snapshot_011.hdf5.tmp").write_bytes(b"")
    (tmp_path / "snapshot_002.hsml.hdf5").write_bytes(b"")
    (tmp_path / "restartfiles").mkdir()
    found = find_snapshots(tmp_path)
    assert found == [tmp_path / "snapshot_002.hdf5", tmp_path / "snapdir_003" / "snapshot_003.0.hdf5",
                     tmp_path / "snapshot_010.hdf5", tmp_path / "snapshot_1000.hdf5"]
    assert find_snapshots(tmp_path, base="other") == [tmp_path / "other_000.hdf5"]
    assert find_snapshots(tmp_path / "nonexistent") == []
    assert read_snapshot(found[1]).npart[0] == 6
