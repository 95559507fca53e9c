import time, numpy as np
from prrr_pin import compiled
from prrr_pin.config import load_config
from prrr_pin.experiment import build
for name in ("drift_corrected", "line_point_to_point", "bounded_qp", "ur5_circle", "panda_circle"):
    exp = build(load_config(f"configs/{name}.yaml")[0])
    why = compiled.unsupported(exp)
    if why:
        print(name, "python path:", why); continue
    a = time.perf_counter(); py = exp.simulate(); b = time.perf_counter()
    # the compiled run, through Experiment.simulate's post-processing by hand
    exp2 = build(load_config(f"configs/{name}.yaml")[0])
    c = time.perf_counter(); co = compiled.simulate(exp2); d = time.perf_counter()
    print(name, "steps", co.n_steps, "max|dq|", np.abs(co.q - py.q).max(), "status", (co.status == py.status).all(),
          "iters", (co.iterations == py.iterations).all(), "box", np.abs(co.qdot_max - py.qdot_max).max(),
          "err", np.abs(co.task_error - py.task_error).max(),
          f"python {1e6*(b-a)/co.n_steps:.1f} us/step, compiled {1e6*(d-c)/co.n_steps:.2f} us/step")
