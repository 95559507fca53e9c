import sys, time
sys.path.insert(0, "cpp/build")
import numpy as np
import _core
from prrr_pin.config import load_config
from prrr_pin.experiment import build
from prrr_pin.limits.velocity import VelocityLimit
from prrr_pin.limits.position import PositionLimit
config, _ = load_config("configs/drift_corrected.yaml")
exp = build(config)
t0 = time.perf_counter(); rec = exp.run(); py_wall = time.perf_counter() - t0
task = exp.tasks[0]
x_des, xd_des = task.reference(rec.t)
vel = next(l for l in exp.limits.limits if isinstance(l, VelocityLimit))
pos = next(l for l in exp.limits.limits if isinstance(l, PositionLimit))
pl = exp.robot.position_limits
ik = config.ik
args = (str(exp.robot.urdf), task.frame, list(task.axes), exp.q0, np.ascontiguousarray(x_des), np.ascontiguousarray(xd_des),
        config.trajectory.dt, ik.wk, ik.wp, ik.wt, np.asarray(task.gain, float), vel.qdot_min, vel.qdot_max,
        list(map(int, pl.q_index)), list(map(int, pl.v_index)), np.asarray(pl.lower, float), np.asarray(pl.upper, float), pos.gain)
best = []
for _ in range(5):
    t0 = time.perf_counter(); q, qdot, status, iters, st = _core.drift_qp_run(*args); best.append(time.perf_counter() - t0)
n = rec.n_steps
print("steps", n, "max |dq|", np.abs(q - rec.q).max(), "status equal", (status == rec.status).all(), "iters equal", (iters == rec.iterations).all())
print(f"python loop {np.median(rec.step_time.sum(axis=1))*1e6:.1f} us/step (wall {py_wall/n*1e6:.1f}); compiled whole run {min(best)/n*1e6:.2f} us/step, median step {np.median(st)*1e6:.2f} us")
