"""imucal's own Ferraris calibration of the shipped imucal session: the reference that
crates/gaitcal/tests/real.rs compares `gaitcal calibrate ferraris` with (docs/accuracy.md).

    python3 -m venv /tmp/imu && /tmp/imu/bin/pip install imucal==2.6.0 pandas
    /tmp/imu/bin/python scripts/imucal_reference.py

imucal (MIT) takes g = 9.81 and each accelerometer axis's offset from its own two poses;
gaitcal takes g0 = 9.80665 and the offset from all six poses (their least-squares solution).
"""

import json
import pathlib

import numpy as np
import pandas as pd
from imucal import FerrarisCalibration, ferraris_regions_from_section_list

ROOT = pathlib.Path(__file__).resolve().parents[1] / "fixtures" / "real" / "imucal"
data = pd.read_csv(ROOT / "ferraris_session.csv", index_col=0)
sections = pd.DataFrame(json.loads((ROOT / "ferraris_sections.json").read_text())).T
info = FerrarisCalibration().compute(
    ferraris_regions_from_section_list(data, sections),
    sampling_rate_hz=102.4,
    from_acc_unit="m/s^2",
    from_gyr_unit="deg/s",
)
np.set_printoptions(precision=5, suppress=True)
print("acc offset (m/s²)", info.b_a)
print("acc matrix K_a·R_a\n", info.K_a @ info.R_a)
print("gyro offset (deg/s)", info.b_g)
print("gyro matrix K_g·R_g\n", info.K_g @ info.R_g)
