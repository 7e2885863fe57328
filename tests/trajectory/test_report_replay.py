"""The PUMA report's ODE45 ranking (Section 4.3.2: Peisekah followed most accurately, then Gutman,
then the piecewise constant acceleration) is reproduced with the report's replay — torques on 221
intervals, interpolated — and is set by that discretization, not by the integrator."""
import numpy as np

import kinegen
from kinegen import trajectory as tr
from kinegen.trajectory.dynamics import report_settings

Q0 = np.radians([-35, -85, 0, 0, 0, 0])  # the report example planned on the PUMA 560 (it has inertial data)
QF = np.radians([-90.0072, -161.1321, -15.0342, -90.0071, 90.0005, 3.8338])


def test_report_ranking_comes_from_the_torque_discretization():
    k = kinegen.load("puma560", kernels=["rnea", "forward_dynamics"])
    assert report_settings() == {"samples": 221, "method": "RK45", "rtol": 1e-3, "atol": 1e-6, "max_step": 1e-3}
    motions = {name: tr.synchronized(name, Q0, QF, np.radians(90), np.radians(180)) for name in tr.PROFILES}
    sampled = {name: tr.replay(k, m, n=60, samples=221).error for name, m in motions.items()}  # 221 intervals
    assert sampled["peisekah"] < sampled["gutman"] < sampled["const-accel"]
    assert sampled["gutman"] > 5 * sampled["peisekah"]
    # with the torques at every step even the roughest profile is followed 100 times better
    assert tr.replay(k, motions["const-accel"], n=60).error < 1e-2 * min(sampled.values())
