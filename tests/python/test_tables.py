"""read_energy / read_timings: header of names, comma-separated float rows."""
import numpy as np
import pytest

from virial_analysis import read_energy, read_timings

ENERGY_HEADER = "time,step,e_kin,e_therm,e_pot,e_total,px,py,pz"


def write(tmp_path, text, name="energy.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_energy_columns_and_values(tmp_path):
    path = write(tmp_path, ENERGY_HEADER + "\n0,0,0,1.5,-2,-0.5,0,0,0\n0.01,3,1e-3,1.499,-2.0,-0.5,1e-17,0,-2e-17\n")
    table = read_energy(path)
    assert list(table) == ENERGY_HEADER.split(",")
    assert all(a.dtype == np.float64 and a.shape == (2,) for a in table.values())
    np.testing.assert_array_equal(table["time"], [0.0, 0.01])
    np.testing.assert_array_equal(table["step"], [0, 3])
    np.testing.assert_array_equal(table["pz"], [0.0, -2e-17])


@pytest.mark.parametrize("ending", ["", "\n", "\n\n", "\r\n"])
def test_trailing_newlines(tmp_path, ending):
    body = "\n".join([ENERGY_HEADER, "0,0,0,1,0,1,0,0,0", "0.1,1,0,1,0,1,0,0,0"])
    if ending == "\r\n":
        body = body.replace("\n", "\r\n")
    table = read_energy(write(tmp_path, body + ending))
    np.testing.assert_array_equal(table["time"], [0.0, 0.1])


def test_single_row_and_header_only(tmp_path):
    table = read_energy(write(tmp_path, ENERGY_HEADER + "\n1,2,3,4,5,6,7,8,9\n"))
    assert table["pz"].shape == (1,) and table["pz"][0] == 9.0
    empty = read_energy(write(tmp_path, ENERGY_HEADER + "\n", "empty.csv"))
    assert list(empty) == ENERGY_HEADER.split(",") and all(a.shape == (0,) for a in empty.values())


def test_spaces_comments_and_repeated_header(tmp_path):
    text = ("# time, step, e_kin\n"
            "0, 0, 1.0\n"
            "# restarted\n"
            "time,step,e_kin\n"
            "1.0, 5, nan\n")
    table = read_energy(write(tmp_path, text))
    assert list(table) == ["time", "step", "e_kin"]
    np.testing.assert_array_equal(table["step"], [0, 5])
    assert np.isnan(table["e_kin"][1])


def test_partial_last_row_of_a_running_simulation_is_dropped(tmp_path):
    table = read_energy(write(tmp_path, ENERGY_HEADER + "\n0,0,0,1,0,1,0,0,0\n0.1,1,0,1"))
    np.testing.assert_array_equal(table["time"], [0.0])


def test_malformed_row_is_an_error(tmp_path):
    path = write(tmp_path, ENERGY_HEADER + "\n0,0,0,1,0,1,0,0,0\n0.1,1,0\n0.2,2,0,1,0,1,0,0,0\n")
    with pytest.raises(ValueError, match=r"energy\.csv:3"):
        read_energy(path)
    with pytest.raises(ValueError, match="empty"):
        read_energy(write(tmp_path, "\n\n", "blank.csv"))


def test_timings(tmp_path):
    header = "step,time,dt,n_active,wall,domain,gravity,density,force,io"
    rows = ["0,0,0.001,288,0.5,0.01,0,0.2,0.25,0.04", "1,0.001,0.001,100,0.1,0,0,0.05,0.05,0"]
    table = read_timings(write(tmp_path, "\n".join([header] + rows) + "\n", "timings.csv"))
    assert list(table) == header.split(",")
    np.testing.assert_array_equal(table["n_active"], [288, 100])
    np.testing.assert_allclose(table["wall"].sum(), 0.6)
