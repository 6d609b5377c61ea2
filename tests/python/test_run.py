# Graph.run: shipped graphs on arrays, bit-identical to the command; located errors.
import numpy as np
import pytest
import sensorflow as sf
from conftest import read_csv

FIG4 = "graphs/paper/fig4_step.toml"


def test_a_shipped_graph_gives_the_commands_numbers(source_dir, run_cli, tmp_path):
    run_cli("run", source_dir / FIG4, "--out", tmp_path / "cli")
    cli = read_csv(tmp_path / "cli" / "fig4_step.csv")
    g = sf.Graph.load(source_dir / FIG4, out_dir=tmp_path / "py")
    r = g.run(outputs=["ekf.signal", "ekf.signal_std", "measured"])
    assert np.array_equal(r["ekf.signal"], cli["estimate"])
    assert np.array_equal(r["ekf.signal_std"], cli["estimate_std"])
    assert np.array_equal(r["measured"], cli["measured"])
    # the sinks' figures, and the graph's own output file, as the command's
    assert r.figures["error_stats.rms"] == pytest.approx(np.sqrt(np.mean(
        (cli["estimate"] - cli["truth"]) ** 2)), rel=1e-12)
    assert (tmp_path / "py" / "fig4_step.csv").read_text() == \
        (tmp_path / "cli" / "fig4_step.csv").read_text()


def test_arrays_in_place_of_sources_are_bit_identical(source_dir, run_cli, tmp_path):
    run_cli("run", source_dir / FIG4, "--out", tmp_path)
    cli = read_csv(tmp_path / "fig4_step.csv")
    g = sf.Graph.load(source_dir / FIG4, out_dir=tmp_path / "py")
    # the recorded truth and offset fed back as arrays (float32 would not be exact: float64)
    r = g.run(inputs={"truth": cli["truth"], "offset": cli["true_offset"]},
              outputs=["ekf.signal", "ekf.offset"])
    assert np.array_equal(r["ekf.signal"], cli["estimate"])
    assert np.array_equal(r["ekf.offset"], cli["offset"])
    assert r.streams["ekf.signal"]["sample_rate_hz"] == 1.0  # the replaced blocks' own rate


def test_settings_and_chunk_size_do_not_change_results(source_dir):
    base = sf.Graph.load(source_dir / FIG4).run(outputs=["ekf.signal"])["ekf.signal"]
    for chunk in (1, 7, 4096):
        r = sf.Graph.load(source_dir / FIG4, chunk_size=chunk).run(outputs=["ekf.signal"])
        assert np.array_equal(r["ekf.signal"], base)
    slower = sf.Graph.load(source_dir / FIG4,
                           set={"ekf.signal_variance_per_step": 1e-5}).run(outputs=["ekf.signal"])
    assert not np.array_equal(slower["ekf.signal"], base)


CHAIN = """
[graph]
connections = ["imu.gyro -> lp -> out", "imu.temperature -> t"]
[blocks.imu]
type = "csv_source"
path = "recording.csv"
sample_rate_hz = 100.0
[blocks.lp]
type = "butterworth"
order = 4
cutoff_hz = 5.0
[blocks.out]
type = "stats"
[blocks.t]
type = "stats"
"""


def test_multichannel_arrays_match_per_axis_runs():
    rng = np.random.default_rng(1)
    gyro = rng.normal(size=(5000, 3))
    temperature = 25 + rng.normal(size=5000)
    g = sf.Graph.from_toml(CHAIN)
    r = g.run(inputs={"imu": {"gyro": gyro, "temperature": temperature}},
              units={"imu.gyro": "deg/s"}, outputs=["lp.out"])
    assert r["lp.out"].shape == (5000, 3)
    assert r.streams["lp.out"]["channels"] == ["x", "y", "z"]
    assert r.streams["lp.out"]["unit"] == "deg/s"
    for axis in range(3):
        one = g.run(inputs={"imu": {"gyro": gyro[:, axis], "temperature": temperature}},
                    outputs=["lp.out"])
        assert np.array_equal(one["lp.out"], r["lp.out"][:, axis])
    # one channel of a multichannel stream stays two-dimensional; a reversed view reads in place
    one = g.run(inputs={"imu": {"gyro": gyro[::-1, :1], "temperature": temperature}},
                outputs=["lp.out"])
    assert one["lp.out"].shape == (5000, 1)
    assert np.array_equal(one["lp.out"][:, 0], g.run(
        inputs={"imu": {"gyro": gyro[::-1, 0].copy(), "temperature": temperature}},
        outputs=["lp.out"])["lp.out"])
    # a strided view and integer samples are read as they are
    as_int = (gyro * 1000).astype(np.int16)
    r16 = g.run(inputs={"imu": {"gyro": as_int[:, ::2], "temperature": temperature}},
                outputs=["lp.out"], channels={"imu.gyro": ["x", "z"]})
    ref = g.run(inputs={"imu": {"gyro": as_int[:, ::2].astype(float),
                                "temperature": temperature}}, outputs=["lp.out"],
                channels={"imu.gyro": ["x", "z"]})
    assert np.array_equal(r16["lp.out"], ref["lp.out"])


def test_timestamps_make_an_irregular_stream():
    t = np.cumsum(np.full(200, 0.01)) + 5.0
    t[100:] += 0.2  # a gap of 20 samples
    g = sf.Graph.from_toml("""
[graph]
connections = ["src -> k -> out"]
[blocks.src]
type = "csv_source"
path = "x.csv"
[blocks.k]
type = "gain"
k = 2.0
[blocks.out]
type = "stats"
""")
    r = g.run(inputs={"src": np.ones(200)}, time=t, outputs=["k"])
    assert np.array_equal(r.times["k"], t)
    assert r.streams["k"]["start_time_s"] == t[0]
    assert r.streams["k"]["sample_rate_hz"] == pytest.approx(100.0)
    with pytest.raises(ValueError, match="sample 100"):
        t[100] = t[99]
        g.run(inputs={"src": np.ones(200)}, time=t)


def test_graph_errors_are_located_with_a_hint():
    text = CHAIN.replace("cutoff_hz = 5.0", "cutof_hz = 5.0")
    with pytest.raises(sf.GraphError) as caught:
        sf.Graph.from_toml(text, name="chain.toml").validate()
    d = [d for d in caught.value.diagnostics if "cutof_hz" in d.message][0]
    assert d.file.endswith("chain.toml")
    assert (d.line, d.column) == (11, 1)
    assert "cutoff_hz" in d.hint
    assert "chain.toml:11:1" in str(caught.value)


def test_what_run_is_asked_is_checked_too():
    g = sf.Graph.from_toml(CHAIN)
    with pytest.raises(sf.GraphError, match="did you mean 'imu'"):
        g.run(inputs={"imu2": np.zeros(10)}, sample_rate_hz=1.0)
    with pytest.raises(sf.GraphError, match="reads 2 ports of 'imu'"):
        g.run(inputs={"imu": np.zeros(10)})
    with pytest.raises(sf.GraphError) as caught:
        g.run(inputs={"imu": {"gyro": np.zeros(10), "temperature": np.zeros(10)}},
              outputs=["lp.ot"])
    assert caught.value.diagnostics[0].file == "outputs[0]"
    assert "did you mean 'out'" in caught.value.diagnostics[0].hint
    with pytest.raises(sf.GraphError, match="only a source"):
        g.run(inputs={"lp": np.zeros(10)}, sample_rate_hz=1.0)
    with pytest.raises(TypeError, match="cannot be a stream"):
        g.run(inputs={"imu": {"gyro": np.array(["a"]), "temperature": np.zeros(1)}})
    with pytest.raises(ValueError, match="has no channels"):
        g.run(inputs={"imu": {"gyro": np.zeros((3, 0)), "temperature": np.zeros(3)}})
    with pytest.raises(ValueError, match="a rate is positive"):
        g.run(inputs={"imu": {"gyro": np.zeros(3), "temperature": np.zeros(3)}},
              sample_rate_hz=-1.0)
    with pytest.raises(sf.GraphError, match="asked for twice"):
        g.run(inputs={"imu": {"gyro": np.zeros(3), "temperature": np.zeros(3)}},
              outputs=["lp", "lp"])
    with pytest.raises(ValueError, match="differ in length"):
        g.run(inputs={"imu": {"gyro": np.zeros(3), "temperature": np.zeros(4)}})


def test_a_failing_run_raises_the_commands_message_and_keeps_outputs(tmp_path, source_dir):
    graph = tmp_path / "g.toml"
    graph.write_text("""
[graph]
connections = ["src -> file.value"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["value"]
[blocks.file]
type = "csv_sink"
path = "out.csv"
columns = ["value"]
""")
    (tmp_path / "data.csv").write_text("value\n1\n2\nthree\n")
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "out.csv").write_text("before\n")
    with pytest.raises(sf.RunError, match=r"data.csv:4: column 1 \(value\): not a number"):
        sf.Graph.load(graph, set={"src.sample_rate_hz": 10.0}, out_dir=tmp_path / "out").run()
    assert (tmp_path / "out" / "out.csv").read_text() == "before\n"
