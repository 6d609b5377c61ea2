#!/usr/bin/env python3
"""Writes the HDF5 and MATLAB files the hdf5_source, hdf5_sink and mat_source tests read, with
independent writers: h5py (HDF5), scipy.io.savemat (MATLAB v5) and hdf5storage (MATLAB v7.3, the
HDF5-based format MATLAB writes with -v7.3). Also rebuilds the original MATLAB v7.3 layout of one
real recording from its CSV copy: gyroBuffer, an N x 4 matrix [time, x, y, z] as the source
repository's mpu6050_gyroscope.mat holds it (stored column-major: h5py sees 4 x N).

    /usr/bin/python3 scripts/reference/formats_hdf5_mat.py   # needs python3-h5py, python3-scipy,
                                                             # python3-hdf5storage
"""
import pathlib

import h5py
import hdf5storage
import numpy as np
import scipy.io

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = ROOT / "tests" / "reference" / "formats"


def imu_arrays(n=500):
    rng = np.random.default_rng(17)
    t = 10.0 + np.cumsum(rng.uniform(0.008, 0.012, n))  # irregular, as real loggers are
    gyro = np.column_stack([np.sin(t), np.cos(t), 0.1 * t]) + rng.normal(0, 0.01, (n, 3))
    temperature = (25.0 + 0.01 * np.arange(n)).astype(np.float32)  # stored as float32
    return t, gyro, temperature


def as_matlab_writes_it(path):
    """MATLAB stores MATLAB_class as a NULLTERM string; hdf5storage writes NULLPAD, which
    matio (reading it as NULLTERM of the same size) would cut to 'doubl'."""
    with h5py.File(path, "r+") as f:
        for obj in [f] + [f[k] for k in f]:
            if "MATLAB_class" not in obj.attrs:
                continue
            value = bytes(obj.attrs["MATLAB_class"])
            del obj.attrs["MATLAB_class"]
            kind = h5py.h5t.C_S1.copy()
            kind.set_size(len(value))
            kind.set_strpad(h5py.h5t.STR_NULLTERM)
            attribute = h5py.h5a.create(obj.id, b"MATLAB_class", kind,
                                        h5py.h5s.create(h5py.h5s.SCALAR))
            attribute.write(np.array(value, dtype=f"S{len(value)}"), mtype=kind)  # bytes as they are


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    t, gyro, temperature = imu_arrays()
    with h5py.File(OUT / "imu.h5", "w") as f:
        g = f.create_group("imu")
        d = g.create_dataset("gyro", data=gyro, chunks=(128, 3))
        d.attrs["units"] = "deg/s"
        d.attrs["channels"] = ["x", "y", "z"]
        d.attrs["sample_rate_hz"] = 100.0
        g.create_dataset("temperature", data=temperature).attrs["units"] = "degC"
        g.create_dataset("time", data=t).attrs["units"] = "s"
        # channels-first, as a column-major writer stores an N x 3 matrix
        f.create_dataset("gyro_transposed", data=gyro.T)
    buffer = np.column_stack([t, gyro])  # MATLAB: N x 4, [time, x, y, z]
    scipy.io.savemat(OUT / "imu_v5.mat", {"gyroBuffer": buffer, "gyroColumns": buffer.T,
                                          "note": "v5"})
    scipy.io.savemat(OUT / "imu_v7_compressed.mat", {"gyroBuffer": buffer},
                     do_compression=True)  # zlib, as MATLAB's default v7 format
    hdf5storage.savemat(str(OUT / "imu_v73.mat"), {"gyroBuffer": buffer}, format="7.3",
                        matlab_compatible=True)
    as_matlab_writes_it(OUT / "imu_v73.mat")
    np.savetxt(OUT / "imu_expected.csv", np.column_stack([t, gyro, temperature]),
               delimiter=",", header="time_s,gyro_x,gyro_y,gyro_z,temperature", comments="",
               fmt="%.17g")

    # The real recording in its source layout (data/mpu6050/README.md)
    rec = np.genfromtxt(ROOT / "data" / "mpu6050" / "rotate-2x360-ccw-z.csv", delimiter=",",
                        names=True)
    gyro_buffer = np.column_stack([rec["time_s"], rec["gyro_x_dps"], rec["gyro_y_dps"],
                                   rec["gyro_z_dps"]])
    target = ROOT / "data" / "mpu6050" / "mat" / "rotate-2x360-ccw-z-gyroscope.mat"
    target.parent.mkdir(parents=True, exist_ok=True)
    hdf5storage.savemat(str(target), {"gyroBuffer": gyro_buffer}, format="7.3",
                        matlab_compatible=True)
    as_matlab_writes_it(target)
    with h5py.File(target, "r") as f:
        print(target.name, "gyroBuffer as HDF5 sees it:", f["gyroBuffer"].shape)


if __name__ == "__main__":
    main()
