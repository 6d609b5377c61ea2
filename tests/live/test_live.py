# Live sources and sinks through the command, each wait bounded: pipes, UDP, a serial port (a
# pseudo-terminal pair), ZeroMQ, and what Ctrl-C leaves of a live run's files.
import json
import math
import pathlib
import os
import signal
import socket
import struct
import subprocess
import time

import numpy as np
import pytest

CLI = os.environ.get("SENSORFLOW_CLI", "sensorflow")


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until(condition, timeout=10.0, what="the command"):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return
        time.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what}")


def udp_port_taken(port):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.bind(("127.0.0.1", port))
            return False
        except OSError:
            return True


def has_open(pid, path):
    try:
        return any(os.readlink(f"/proc/{pid}/fd/{fd}") == path
                   for fd in os.listdir(f"/proc/{pid}/fd"))
    except OSError:
        return False


def graph(tmp_path, text, name="g.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def csv_rows(path):
    lines = path.read_text().splitlines()
    return lines[0].split(","), [[float(v) for v in line.split(",")] for line in lines[1:]]


PIPE = """
[graph]
connections = ["in.rate -> k -> out.rate", "k -> file.rate"]
[blocks.in]
type = "pipe_source"
columns = ["rate"]
sample_rate_hz = 100.0
{extra}
[blocks.k]
type = "gain"
k = 2.0
[blocks.out]
type = "stdout_sink"
columns = ["rate"]
time = false
[blocks.file]
type = "csv_sink"
path = "live.csv"
columns = ["rate"]
"""


def test_a_pipe_into_the_command_ends_cleanly_at_its_end(tmp_path):
    g = graph(tmp_path, PIPE.format(extra=""))
    done = subprocess.run([CLI, "run", g, "--out", tmp_path / "out"], input="1\n2\nx,y\n3\n4",
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 0, done.stderr
    assert done.stdout == "rate\n2\n4\n6\n8\n"  # the figures went to stderr
    assert "skipped: stdin line 3" in done.stderr and "in.bad_input = 1" in done.stderr
    header, rows = csv_rows(tmp_path / "out" / "live.csv")
    assert header == ["time_s", "rate"] and [r[1] for r in rows] == [2, 4, 6, 8]
    times = [r[0] for r in rows]
    assert all(b > a for a, b in zip(times, times[1:]))  # arrival times, increasing
    assert abs(times[0] - time.time()) < 60


def test_binary_records_with_their_own_time_column(tmp_path):
    g = graph(tmp_path, PIPE.format(extra='format = "float64"\nfields = ["t", "rate"]\n'
                                          'time_column = "t"'))
    data = np.array([[0.5, 1.0], [0.75, 2.0], [1.0, 3.0]]).astype("<f8").tobytes()
    done = subprocess.run([CLI, "run", g, "--out", tmp_path / "out"], input=data,
                          capture_output=True, timeout=30)
    assert done.returncode == 0, done.stderr
    _, rows = csv_rows(tmp_path / "out" / "live.csv")
    assert rows == [[0.5, 2.0], [0.75, 4.0], [1.0, 6.0]]


def test_bad_input_can_stop_the_run_naming_the_line(tmp_path):
    g = graph(tmp_path, PIPE.format(extra='bad_input = "error"'))
    done = subprocess.run([CLI, "run", g, "--out", tmp_path / "out"], input="1\n2\noops\n",
                          capture_output=True, text=True, timeout=30)
    assert done.returncode != 0
    assert "stdin line 3, field 1 (rate): not a number: 'oops'" in done.stderr
    # a live run's file keeps what was processed before the failure
    _, rows = csv_rows(tmp_path / "out" / "live.csv")
    assert [r[1] for r in rows] == [2, 4]


def test_ctrl_c_leaves_a_complete_file_up_to_the_last_sample(tmp_path):
    fifo = tmp_path / "feed"
    os.mkfifo(fifo)
    text = PIPE.format(extra=f'path = "{fifo}"') + """
[blocks.stats]
type = "stats"
path = "stats.json"
[blocks.h5]
type = "hdf5_sink"
path = "live.h5"
columns = ["rate"]
"""
    text = text.replace('"k -> file.rate"]', '"k -> file.rate", "k -> stats", "k -> h5.rate"]')
    g = graph(tmp_path, text)
    p = subprocess.Popen([CLI, "run", g, "--out", tmp_path / "out", "--quiet"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    with open(fifo, "w") as writer:
        for i in range(100):
            writer.write(f"{i}\n")
        writer.flush()
        out = tmp_path / "out" / "live.csv"
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:  # the file grows as the samples come
            if out.exists() and len(out.read_text().splitlines()) == 101:
                break
            time.sleep(0.02)
        assert len(out.read_text().splitlines()) == 101
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=10)
        stopped = time.monotonic() - sent
    assert p.returncode == 130, err
    assert stopped < 1.0
    assert "every output holds what was processed" in err
    header, rows = csv_rows(out)
    assert [r[1] for r in rows] == [2.0 * i for i in range(100)]
    stats = json.loads((tmp_path / "out" / "stats.json").read_text())
    assert stats["count"] == 100
    h5py = pytest.importorskip("h5py")
    with h5py.File(tmp_path / "out" / "live.h5") as f:  # a valid file, every sample in it
        assert list(f["rate"][:]) == [2.0 * i for i in range(100)]


UDP = """
[graph]
connections = ["in.rate -> k -> out.rate", "k -> file.rate"]
[blocks.in]
type = "udp_source"
port = {port_in}
fields = ["seq", "rate"]
columns = ["rate"]
sequence_column = "seq"
sample_rate_hz = 1000.0
idle_timeout_s = 1.0
[blocks.k]
type = "gain"
k = -1.0
[blocks.out]
type = "udp_sink"
port = {port_out}
columns = ["rate"]
sequence = true
[blocks.file]
type = "csv_sink"
path = "udp.csv"
columns = ["rate"]
"""


def test_udp_in_and_out_counts_loss_and_reordering(tmp_path):
    port_in, port_out = free_port(), free_port()
    receiver = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    receiver.bind(("127.0.0.1", port_out))
    receiver.settimeout(5)
    g = graph(tmp_path, UDP.format(port_in=port_in, port_out=port_out))
    p = subprocess.Popen([CLI, "run", g, "--out", tmp_path / "out", "--realtime"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    wait_until(lambda: udp_port_taken(port_in), what="the graph to listen")
    sent = [s for s in range(200) if s != 50]  # sample 50 is lost on the way
    sent[100], sent[101] = sent[101], sent[100]  # two swapped: one comes too late
    for s in sent:
        sender.sendto(f"{s},{s * 0.5}\n".encode(), ("127.0.0.1", port_in))
    sender.sendto(b"\xff\xfe not numbers", ("127.0.0.1", port_in))
    got = []
    while sum(len(d.splitlines()) for d in got) < 198:  # rows, several to a datagram
        got.append(receiver.recv(65536).decode())
    out, err = p.communicate(timeout=20)
    assert p.returncode == 0, err
    assert "in.lost_samples = 1" in out and "in.reordered_samples = 1" in out
    assert "in.bad_input = 1" in out and "in.datagrams = 200" in out
    assert "1 samples lost, 1 came out of order and 0 twice" in out
    assert "latency from a source's hand-over" in out
    kept = [s for s in sent if s != sent[101]]
    rows = [line.split(",") for datagram in got for line in datagram.splitlines()]
    assert [float(r[2]) for r in rows] == [-0.5 * s for s in kept]
    assert [int(float(r[0])) for r in rows] == list(range(198))  # the sink's own sequence
    _, file_rows = csv_rows(tmp_path / "out" / "udp.csv")
    assert len(file_rows) == 198


def test_a_serial_port_that_goes_away_ends_the_run_with_what_it_read(tmp_path):
    master, slave = os.openpty()
    device = os.ttyname(slave)
    g = graph(tmp_path, f"""
[graph]
connections = ["in.x -> file.x"]
[blocks.in]
type = "serial_source"
device = "{device}"
baud = 115200
columns = ["x"]
sample_rate_hz = 10.0
[blocks.file]
type = "csv_sink"
path = "serial.csv"
columns = ["x"]
""")
    p = subprocess.Popen([CLI, "run", g, "--out", tmp_path / "out"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    wait_until(lambda: has_open(p.pid, device), what="the graph to open the port")
    time.sleep(0.2)  # and to set it up (raw mode)
    os.write(master, b"1.5\r\n2.5\r\n3.5\r\n")
    out = tmp_path / "out" / "serial.csv"
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and not (out.exists() and
                                               len(out.read_text().splitlines()) == 4):
        time.sleep(0.02)
    os.close(master)  # unplugged
    os.close(slave)
    stdout, stderr = p.communicate(timeout=10)
    assert p.returncode == 0, stderr
    assert "went away" in stdout
    _, rows = csv_rows(out)
    assert [r[1] for r in rows] == [1.5, 2.5, 3.5]


def test_serial_mistakes_are_located(tmp_path):
    g = graph(tmp_path, """
[graph]
connections = ["in.x -> file.x"]
[blocks.in]
type = "serial_source"
device = "/dev/nonexistent-port"
baud = 12345
columns = ["x"]
sample_rate_hz = 10.0
[blocks.file]
type = "null"
""".replace('"in.x -> file.x"', '"in.x -> file"'))
    for command in ("validate", "run"):  # validate finds it too
        done = subprocess.run([CLI, command, g], capture_output=True, text=True, timeout=30)
        assert done.returncode == 3  # an invalid graph: nothing ran
        assert "g.toml:7:8" in done.stderr and "baud rate 12345" in done.stderr
    g.write_text(g.read_text().replace("12345", "9600"))
    done = subprocess.run([CLI, "run", g], capture_output=True, text=True, timeout=30)
    assert done.returncode == 3
    assert "g.toml:6:10" in done.stderr
    assert "cannot open serial port '/dev/nonexistent-port'" in done.stderr


def test_zeromq_in_and_out_as_gnu_radio_streams(tmp_path):
    zmq = pytest.importorskip("zmq")
    context = zmq.Context()
    pub = context.socket(zmq.PUB)
    port = pub.bind_to_random_port("tcp://127.0.0.1")
    sub = context.socket(zmq.SUB)
    sub.setsockopt(zmq.SUBSCRIBE, b"")
    sub.setsockopt(zmq.RCVTIMEO, 5000)
    endpoint_out = f"ipc://{tmp_path}/out.ipc"
    sub.connect(endpoint_out)
    g = graph(tmp_path, f"""
[graph]
connections = ["in.x -> k -> out.x"]
[blocks.in]
type = "zmq_source"
endpoint = "tcp://127.0.0.1:{port}"
format = "float32"
columns = ["x"]
sample_rate_hz = 1000.0
idle_timeout_s = 1.5
[blocks.k]
type = "gain"
k = 10.0
[blocks.out]
type = "zmq_sink"
endpoint = "{endpoint_out}"
format = "float32"
time = false
columns = ["x"]
""")
    p = subprocess.Popen([CLI, "run", g, "--out", tmp_path / "out"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    # ZeroMQ drops what a PUB sends before a subscriber is connected: prime both ends until a
    # primer comes back through the graph, then send the data.
    sub.setsockopt(zmq.RCVTIMEO, 100)
    deadline = time.monotonic() + 15
    while True:
        assert time.monotonic() < deadline, "the graph never answered"
        pub.send(np.full(2, -1.0, dtype="<f4").tobytes())
        try:
            sub.recv()
            break
        except zmq.Again:
            pass
    sub.setsockopt(zmq.RCVTIMEO, 5000)
    chunks = [np.arange(k * 100, (k + 1) * 100, dtype="<f4") for k in range(5)]
    for c in chunks:
        pub.send(c.tobytes())  # GNU Radio's ZMQ PUB Sink: raw float32 items
    got = []
    while sum(len(g) for g in got) < 500:
        message = np.frombuffer(sub.recv(), dtype="<f4")
        got.append(message[message != -10.0])  # primers still on their way
    out, err = p.communicate(timeout=20)
    assert p.returncode == 0, err
    assert np.array_equal(np.concatenate(got), 10 * np.concatenate(chunks))
    context.destroy(linger=0)


GYRO_CHAIN = pathlib.Path(os.environ.get("SENSORFLOW_SOURCE_DIR",
                                         pathlib.Path(__file__).resolve().parents[2])) / \
    "graphs" / "live" / "gyro_chain.toml"


def test_the_shipped_live_chain_gives_the_same_numbers_sample_by_sample(tmp_path):
    lines = [f"{i / 100},{0.5 + 0.2 * math.sin(i / 50)},{25 + 0.001 * i}\n" for i in range(600)]
    at_once = subprocess.run([CLI, "run", GYRO_CHAIN, "--out", tmp_path / "a"],
                             input="".join(lines), capture_output=True, text=True, timeout=60)
    assert at_once.returncode == 0, at_once.stderr
    p = subprocess.Popen([CLI, "run", GYRO_CHAIN, "--out", tmp_path / "b", "--realtime"],
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    for k, line in enumerate(lines):  # the first samples one at a time, as a slow logger
        p.stdin.write(line)
        if k < 20:
            p.stdin.flush()
            time.sleep(0.01)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 0, err
    assert out == at_once.stdout
    assert len(out.splitlines()) == 601 and out.startswith("time_s,rate,rate_std\n")
    assert "latency from a source's hand-over" in err


def test_an_input_without_newlines_is_cut_into_bad_lines_not_held_whole(tmp_path):
    g = graph(tmp_path, PIPE.format(extra=""))
    data = b"x" * (3 << 20) + b"\n5\n"  # 3 MiB that are not lines, then one good line
    done = subprocess.run([CLI, "run", g, "--out", tmp_path / "out"], input=data,
                          capture_output=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout == b"rate\n10\n"
    assert b"in.bad_input = 3" in done.stderr


def test_a_real_recording_piped_in_gives_the_file_graphs_angle(tmp_path):
    # The MPU6050 turn about z (data/mpu6050), sent line by line through stdin: the live source
    # takes the recording's own times, and the integrated angle is the csv_source graph's.
    root = GYRO_CHAIN.parents[2]
    offset = (root / "graphs" / "real" / "static_offset.toml").read_text()
    c = float(offset.split("c = ")[1].split()[0])
    g = graph(tmp_path, f"""
[graph]
connections = ["in.gyro_z_dps -> unbias -> angle -> done"]
[blocks.in]
type = "pipe_source"
header = true
fields = ["time_s", "gx", "gy", "gyro_z_dps", "ax", "ay", "az", "t"]
columns = ["gyro_z_dps"]
units = ["deg/s"]
time_column = "time_s"
sample_rate_hz = 450.0
[blocks.unbias]
type = "offset"
c = {c!r}
[blocks.angle]
type = "integrate"
[blocks.done]
type = "null"
""")
    recording = (root / "data" / "mpu6050" / "rotate-2x360-ccw-z.csv").read_text()
    live = subprocess.run([CLI, "run", g], input=recording, capture_output=True, text=True,
                          timeout=60)
    assert live.returncode == 0, live.stderr
    batch = subprocess.run([CLI, "run", root / "graphs" / "real" / "rotate-2x360-ccw-z.toml"],
                           capture_output=True, text=True, timeout=60)
    def final(out):
        return [l for l in out.splitlines() if l.startswith("angle.final_value")]
    assert final(live.stdout) == final(batch.stdout) != []
    assert "in.samples = 2393" in live.stdout
