# hdf5_source, hdf5_sink and mat_source against files independent writers made: every value
# read back exactly, at any chunk size; missing datasets and variables named with those that
# exist; the real recording's MATLAB layout gives the CSV copy's angle.
import os
import pathlib
import subprocess

import numpy as np
import pytest

CLI = os.environ.get("SENSORFLOW_CLI", "sensorflow")
ROOT = pathlib.Path(os.environ.get("SENSORFLOW_SOURCE_DIR",
                                   pathlib.Path(__file__).resolve().parents[2]))
REF = ROOT / "tests" / "reference" / "formats"
EXPECTED = np.loadtxt(REF / "imu_expected.csv", delimiter=",", skiprows=1)  # t, gyro xyz, temp


def run(tmp_path, text, *args, ok=True):
    graph = tmp_path / "g.toml"
    graph.write_text(text)
    done = subprocess.run([CLI, "run", graph, "--out", tmp_path / "out", *map(str, args)],
                          capture_output=True, text=True, timeout=60)
    assert (done.returncode == 0) == ok, done.stderr
    return done


def read_csv(path):
    return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


HDF5 = f"""
[graph]
connections = ["src.gyro -> file.gyro", "src.temperature -> file.temperature"]
[blocks.src]
type = "hdf5_source"
path = "{REF / 'imu.h5'}"
datasets = {{ gyro = "/imu/gyro", temperature = "/imu/temperature" }}
time_dataset = "/imu/time"
[blocks.file]
type = "csv_sink"
path = "h5.csv"
columns = ["gyro", "temperature"]
"""


@pytest.mark.parametrize("chunk", [1, 7, 4096])
def test_hdf5_datasets_read_exactly_at_any_chunk_size(tmp_path, chunk):
    run(tmp_path, HDF5, "--chunk-size", chunk)
    got = read_csv(tmp_path / "out" / "h5.csv")
    assert np.array_equal(got, EXPECTED)  # float32 temperature widened exactly
    header = (tmp_path / "out" / "h5.csv").read_text().splitlines()[0]
    assert header == "time_s,gyro_x,gyro_y,gyro_z,temperature"  # channels from the attribute


def test_hdf5_channels_first_and_attributes(tmp_path):
    text = HDF5.replace('datasets = { gyro = "/imu/gyro", temperature = "/imu/temperature" }',
                        'datasets = { gyro = "/gyro_transposed", temperature = "/imu/temperature" }'
                        '\nchannels_first = true')
    run(tmp_path, text)
    assert np.array_equal(read_csv(tmp_path / "out" / "h5.csv")[:, 1:4], EXPECTED[:, 1:4])


def test_hdf5_mistakes_name_what_exists(tmp_path):
    done = run(tmp_path, HDF5.replace('"/imu/temperature"', '"/imu/temprature"'), ok=False)
    assert "has no dataset '/imu/temprature'" in done.stderr
    assert "/imu/gyro, /imu/temperature, /imu/time" in done.stderr
    assert "g.toml:7:" in done.stderr
    done = run(tmp_path, HDF5.replace(f"{REF / 'imu.h5'}", f"{REF / 'imu_expected.csv'}"),
               ok=False)
    assert "is not an HDF5 file" in done.stderr
    no_rate = HDF5.replace('time_dataset = "/imu/time"', "").replace(
        '{ gyro = "/imu/gyro", temperature = "/imu/temperature" }',
        '{ temperature = "/imu/temperature" }').replace(
        '"src.gyro -> file.gyro", ', "").replace('["gyro", "temperature"]', '["temperature"]')
    assert "no sample rate" in run(tmp_path, no_rate, ok=False).stderr


SINK = HDF5 + """
[blocks.h5]
type = "hdf5_sink"
path = "out.h5"
columns = ["gyro", "temperature"]
group = "imu"
"""


def test_hdf5_sink_round_trip_with_h5py_and_back(tmp_path):
    h5py = pytest.importorskip("h5py")
    text = SINK.replace('connections = ["src.gyro -> file.gyro", "src.temperature -> file.temperature"]',
                        'connections = ["src.gyro -> h5.gyro", "src.temperature -> h5.temperature"]')
    text = text.replace("[blocks.file]\ntype = \"csv_sink\"\npath = \"h5.csv\"\ncolumns = [\"gyro\", \"temperature\"]\n", "")
    run(tmp_path, text, "--chunk-size", 100)
    with h5py.File(tmp_path / "out" / "out.h5") as f:
        assert np.array_equal(f["imu/gyro"][:], EXPECTED[:, 1:4])
        assert np.array_equal(f["imu/temperature"][:], EXPECTED[:, 4])
        assert np.array_equal(f["imu/time_s"][:], EXPECTED[:, 0])
        assert f["imu/gyro"].attrs["units"] == "deg/s"
        assert list(f["imu/gyro"].attrs["channels"]) == ["x", "y", "z"]
        assert f["imu/gyro"].attrs["sample_rate_hz"] == 100.0
    # and hdf5_source reads the sink's file with what its attributes say
    back = HDF5.replace(f"{REF / 'imu.h5'}", f"{tmp_path / 'out' / 'out.h5'}").replace(
        "/imu/time", "/imu/time_s")
    run(tmp_path, back)
    assert np.array_equal(read_csv(tmp_path / "out" / "h5.csv"), EXPECTED)


def test_a_failed_run_leaves_the_previous_hdf5_file(tmp_path):
    (tmp_path / "data.csv").write_text("x\n1\n2\nbad\n")
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "out.h5").write_bytes(b"previous")
    text = f"""
[graph]
connections = ["src.x -> h5.x"]
[blocks.src]
type = "csv_source"
path = "{tmp_path / 'data.csv'}"
columns = ["x"]
sample_rate_hz = 1.0
[blocks.h5]
type = "hdf5_sink"
path = "out.h5"
columns = ["x"]
"""
    done = run(tmp_path, text, ok=False)
    assert "not a number" in done.stderr
    assert (tmp_path / "out" / "out.h5").read_bytes() == b"previous"
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["out.h5"]  # no temporary left


MAT = """
[graph]
connections = ["src.gyro -> file.gyro"]
[blocks.src]
type = "mat_source"
path = "{path}"
variable = "{variable}"
streams = {{ gyro = {columns} }}
time_column = 1
{extra}
[blocks.file]
type = "csv_sink"
path = "mat.csv"
columns = ["gyro"]
"""


@pytest.mark.parametrize("name", ["imu_v5.mat", "imu_v73.mat", "imu_v7_compressed.mat"])
@pytest.mark.parametrize("chunk", [7, 4096])
def test_mat_files_of_every_version_read_exactly(tmp_path, name, chunk):
    run(tmp_path, MAT.format(path=REF / name, variable="gyroBuffer", columns="[2, 3, 4]",
                             extra=""), "--chunk-size", chunk)
    assert np.array_equal(read_csv(tmp_path / "out" / "mat.csv"), EXPECTED[:, :4])


def test_mat_samples_along_columns(tmp_path):
    run(tmp_path, MAT.format(path=REF / "imu_v5.mat", variable="gyroColumns",
                             columns="[2, 3, 4]", extra='samples_along = "columns"'))
    assert np.array_equal(read_csv(tmp_path / "out" / "mat.csv"), EXPECTED[:, :4])


def test_mat_mistakes_name_what_exists(tmp_path):
    done = run(tmp_path, MAT.format(path=REF / "imu_v5.mat", variable="gyro", columns="[2, 3]",
                                    extra=""), ok=False)
    assert "has no variable 'gyro'" in done.stderr
    assert "gyroBuffer, gyroColumns" in done.stderr and "g.toml:7:12" in done.stderr
    done = run(tmp_path, MAT.format(path=REF / "imu_v5.mat", variable="gyroBuffer",
                                    columns="[2, 3, 5]", extra=""), ok=False)
    assert "column 5 does not exist: 'gyroBuffer' is 500 x 4" in done.stderr
    done = run(tmp_path, MAT.format(path=REF / "imu_v5.mat", variable="note",
                                    columns="[2]", extra=""), ok=False)
    assert "'note' is not a real numeric matrix" in done.stderr


def test_the_recordings_matlab_layout_gives_the_csv_copys_angle():
    def angle(graph):
        done = subprocess.run([CLI, "run", ROOT / "graphs" / "real" / graph],
                              capture_output=True, text=True, timeout=60)
        assert done.returncode == 0, done.stderr
        return [line for line in done.stdout.splitlines() if line.startswith("angle.")]
    from_mat = angle("rotate-2x360-ccw-z-mat.toml")
    assert from_mat == angle("rotate-2x360-ccw-z.toml")
    assert any(line.startswith("angle.final_value = 706.22") for line in from_mat)
