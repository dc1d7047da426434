"""A run's loop shapes and margins, checked in python-control.

    dfacs linearize SCENARIO -o LIN
    dfacs simulate SCENARIO -o RUN
    python3 docs/python_control_loops.py LIN RUN

rebuilds the sampled loop from python-control alone: the plant from
LIN/linear.npz (the 34 states the loops act on, the orbit r_s, v_s left
out as dfacs's loops leave it; python-control's c2d with a zero-order hold
at Ts; the measurement and computation delays as one-sample delays in
series) and the flown controller from RUN/controller.npz. On the
frequencies of RUN/loops.npz (dense: 400 per decade up to Nyquist) it
takes python-control's frequency_response of

- the input sensitivity S = feedback(I, K P, +1) = (I - K P)^-1,
- the complementary sensitivity T = -feedback(K P, I, +1),
- the loop-at-a-time return ratio of each loop j, the other loops closed,
  L_j = -(G_jj + G_jr (I - G_rr)^-1 G_rj) with G = K P,

checks S_j + T_j = 1, compares all three with RUN/loops.npz, and reads each
L_j's margins with python-control's stability_margins on that frequency
data, against RUN/controller.json ("flown" margins): it is given the
dense frequency data, not the state-space loop, on which python-control
0.10 picks its own grid and, on a loop this large, can fall back to a
coarse one and report wrong margins. Exits 1 on a difference beyond the
stated tolerances.
"""

import json
import os
import sys
from pathlib import Path

# Thousands of small solves: a threaded BLAS only contends for the cores
# (90 ms a 102-state solve on this machine's two shared cores, 0.25 ms on one).
for _threads in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_threads, "1")

import control  # noqa: E402
import numpy as np  # noqa: E402

# Beside this script: the same model reading and delay chains as the design there.
from python_control_lqg import delay_system, read_linear  # noqa: E402

# |ours - python-control's| / max(1, |python-control's|) per point.
SHAPE_TOLERANCE = 1e-6
PHASE_TOLERANCE_DEG = 0.05
GAIN_TOLERANCE_DB = 0.05
CROSSOVER_TOLERANCE = 1e-3   # relative


def plant_and_controller(lin_dir, run_dir):
    model = read_linear(lin_dir)
    lin, keep, ts = model.lin, model.keep, model.ts
    ctrl = np.load(Path(run_dir) / "controller.npz")
    commands = [model.inputs.index(str(u)) for u in ctrl["output_names"]]
    measured = [model.outputs.index(str(y)) for y in ctrl["input_names"]]
    a = lin["A"][np.ix_(keep, keep)]
    b = lin["B"][np.ix_(keep, commands)]
    c = lin["C"][np.ix_(measured, keep)]
    plant = control.c2d(control.ss(a, b, c, np.zeros((c.shape[0], b.shape[1]))), ts,
                        method="zoh")
    plant = control.series(delay_system(b.shape[1], model.computation_delay, ts), plant,
                           delay_system(c.shape[0], model.measurement_delay, ts))
    controller = control.ss(ctrl["Ac"], ctrl["Bc"], ctrl["Cc"], ctrl["Dc"], ts)
    return plant, controller, [str(u) for u in ctrl["output_names"]]


def response(system, omega):
    """The complex response (outputs, inputs, frequencies)."""
    r = control.frequency_response(system, omega, squeeze=False)
    return np.asarray(r.frdata)


def return_ratios(g):
    """L_j of each loop j, the others closed, from G (m, m, F)."""
    m = g.shape[0]
    by_frequency = np.moveaxis(g, 2, 0)          # (F, m, m)
    out = np.empty((m, by_frequency.shape[0]), dtype=complex)
    for j in range(m):
        rest = [i for i in range(m) if i != j]
        g_rr = by_frequency[:, rest][:, :, rest]
        closed = np.linalg.solve(np.eye(m - 1) - g_rr, by_frequency[:, rest, j][..., None])[..., 0]
        out[j] = -(by_frequency[:, j, j] + np.sum(by_frequency[:, j, rest] * closed, axis=1))
    return out


def worst(ours, theirs):
    return float(np.max(np.abs(ours - theirs) / np.maximum(1.0, np.abs(theirs))))


def main(lin_dir, run_dir):
    plant, controller, names = plant_and_controller(lin_dir, run_dir)
    loops = np.load(Path(run_dir) / "loops.npz")
    record = json.loads((Path(run_dir) / "controller.json").read_text())
    if [str(n) for n in loops["loop_names"]] != names:
        raise SystemExit("loops.npz names other loops than controller.npz")
    omega = loops["omega"]
    m = len(names)
    open_loop = control.series(plant, controller)          # G = K P
    identity = control.ss([], [], [], np.eye(m), plant.dt)
    s_full = response(control.feedback(identity, open_loop, sign=+1), omega)
    t_full = -response(control.feedback(open_loop, identity, sign=+1), omega)
    s = np.array([s_full[j, j] for j in range(m)])
    t = np.array([t_full[j, j] for j in range(m)])
    l = return_ratios(response(open_loop, omega))
    failures = []
    one = worst(s + t, np.ones_like(s))
    print(f"python-control: max |S + T - 1| = {one:.1e}")
    if one > SHAPE_TOLERANCE:
        failures.append("S + T != 1")
    for key, theirs in (("S", s), ("T", t), ("L", l)):
        e = worst(loops[key], theirs)
        print(f"{key}: largest difference {e:.1e} (relative, at least 1 in the scale)")
        if e > SHAPE_TOLERANCE:
            failures.append(f"{key} differs by {e:.1e}")
    print(f"{'loop':8} {'PM ours':>9} {'PM p-c':>9} {'wc ours':>9} {'wc p-c':>9} "
          f"{'GM ours':>8} {'GM p-c':>8}")
    for j, (name, margins) in enumerate(zip(names, record["flown"]["margins"])):
        gm, pm, _, _, wgc, _ = control.stability_margins(
            control.frd(l[j], omega), returnall=True)
        # python-control lists every crossing; ours keep the smallest |PM|
        # and the smallest upward gain margin (a ratio above 1).
        k = int(np.argmin(np.abs(pm)))
        theirs_pm, theirs_wc = float(pm[k]), float(wgc[k])
        up = [20 * np.log10(g) for g in gm if g > 1]
        theirs_gm = min(up) if up else None
        ours_gm = margins["gain_margin_up_db"]
        print(f"{name:8} {margins['phase_margin_deg']:9.3f} {theirs_pm:9.3f} "
              f"{margins['crossover']:9.4f} {theirs_wc:9.4f} "
              f"{ours_gm if ours_gm is not None else float('nan'):8.3f} "
              f"{theirs_gm if theirs_gm is not None else float('nan'):8.3f}")
        if abs(margins["phase_margin_deg"] - theirs_pm) > PHASE_TOLERANCE_DEG:
            failures.append(f"{name}: phase margin")
        if abs(margins["crossover"] - theirs_wc) > CROSSOVER_TOLERANCE * theirs_wc:
            failures.append(f"{name}: crossover")
        if (ours_gm is None) != (theirs_gm is None) or (
                ours_gm is not None and abs(ours_gm - theirs_gm) > GAIN_TOLERANCE_DB):
            failures.append(f"{name}: gain margin")
    if failures:
        raise SystemExit("; ".join(failures))
    print("loop shapes and margins agree with python-control")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
