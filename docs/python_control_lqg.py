"""A DFACS controller designed in python-control and flown by dfacs simulate.

    dfacs linearize scenarios/taiji-closed-loop.toml -o OUT
    python3 docs/python_control_lqg.py OUT

reads OUT/linear.npz (the continuous reduced model with the scenario's
sensors as C and D, their delays and the computation delay), keeps the 34
states the loops act on (the orbit, r_s and v_s, is left out as dfacs's own
design does: no loop input changes it), discretises with python-control's
own c2d (zero-order hold) at the model's Ts, adds the delays as one-sample
delay systems in series, designs dlqr + dlqe, builds the controller
(predicting estimator and regulator, y -> u) and closes the loop with
python-control's feedback. It writes OUT/controller.npz in the format
`[controller] type = "state-space"` reads, and OUT/python_poles.json, the
closed loop's poles, which the run's controller.json (`flown`) must match.
"""

import json
import sys
from pathlib import Path
from types import SimpleNamespace

import control
import numpy as np

# Natural frequencies each loop is weighted for [rad/s], as the scenario's
# [controller.bandwidth]; estimator three times faster.
BANDWIDTH = {"r_M1": 2.0, "dth_s": 0.3, "r_M2": 0.03, "dth_M1": 0.03, "dth_M2": 0.03,
             "zeta1": 0.1, "zeta2": 0.1}
ESTIMATOR_RATIO = 3.0


def block_of(name):
    """The reduced block an output or state name belongs to (r_M1_2 -> r_M1)."""
    for block in sorted(BANDWIDTH, key=len, reverse=True):
        if name == block or name.startswith(block + "_"):
            return block
    return None


def delay_system(channels, samples, ts):
    """`samples` one-sample delays in series on `channels` channels."""
    one = control.ss(np.zeros((channels, channels)), np.eye(channels),
                     np.eye(channels), np.zeros((channels, channels)), ts)
    system = control.ss([], [], [], np.eye(channels), ts)
    for _ in range(samples):
        system = control.series(system, one)
    return system


def read_linear(folder):
    """FOLDER/linear.npz with its names, Ts, the states the loops act on
    (the orbit, r_s and v_s, left out) and the delays, which must be one
    for every measurement."""
    lin = np.load(Path(folder) / "linear.npz")
    states = list(lin["state_names"])
    delays = set(int(v) for v in lin["output_delay"])
    if len(delays) != 1:
        raise SystemExit("this script delays every measurement alike")
    (measurement_delay,) = delays
    return SimpleNamespace(
        lin=lin,
        inputs=list(lin["input_names"]),
        outputs=list(lin["output_names"]),
        ts=float(lin["Ts"]),
        keep=[i for i, s in enumerate(states) if not s.startswith(("r_s_", "v_s_"))],
        measurement_delay=measurement_delay,
        computation_delay=int(lin["computation_delay"]),
    )


def main(folder):
    model = read_linear(folder)
    lin, inputs, outputs, ts, keep = model.lin, model.inputs, model.outputs, model.ts, model.keep
    measurement_delay, computation_delay = model.measurement_delay, model.computation_delay
    # Every input but TM1's electrostatic force: TM1 flies free.
    loop_inputs = [j for j, u in enumerate(inputs) if not u.startswith("F_E1_")]
    a = lin["A"][np.ix_(keep, keep)]
    b = lin["B"][np.ix_(keep, loop_inputs)]
    c = lin["C"][:, keep]
    d = np.zeros((c.shape[0], b.shape[1]))

    # Inputs scaled to accelerations (u = S u', S = 1/|B column| ~ the mass
    # or inertia): the Riccati equations are then well conditioned.
    s = np.diag(1.0 / np.sqrt(np.sum(b**2, axis=0)))
    plant = control.c2d(control.ss(a, b @ s, c, d), ts, method="zoh")
    plant = control.series(delay_system(b.shape[1], computation_delay, ts), plant,
                           delay_system(c.shape[0], measurement_delay, ts))
    ad, bd, cd = plant.A, plant.B, plant.C
    n = ad.shape[0]

    # Unit weight on the scaled inputs, w^4 on each measured coordinate of
    # the plant's own states, as dfacs's own design weighs them.
    r = np.eye(b.shape[1])
    q = np.zeros((n, n))
    w = np.array([BANDWIDTH[block_of(o)] for o in outputs])
    q_plant = c.T @ np.diag(w**4) @ c
    # A small weight on every plant state as well: Q on the measured
    # coordinates alone leaves TM1's rate about ORF z at |z| = 1 - 7e-12 in
    # scipy's Riccati solution (and at 1 with the layout reordered).
    q[:len(keep), :len(keep)] = q_plant + 1e-6 * np.eye(len(keep))
    k, _, _ = control.dlqr(ad, bd, q, r)
    # Unit process noise on the scaled inputs, measurement noise placing
    # each estimator loop ESTIMATOR_RATIO times faster.
    g = bd
    qn = np.eye(g.shape[1]) * ts
    rn = np.diag(1.0 / (ts * (ESTIMATOR_RATIO * w) ** 4))
    l, _, _ = control.dlqe(ad, g, cd, qn, rn)

    # x_e[k+1] = A x_e + B u' + L (y - C x_e), u = S u' = -S K x_e; the
    # loop is closed on the plant in physical inputs.
    controller = control.ss(ad - bd @ k - l @ cd, l, -s @ k, np.zeros((k.shape[0], l.shape[1])), ts)
    physical = control.ss(ad, bd @ np.linalg.inv(s), cd, plant.D @ np.linalg.inv(s), ts)
    loop = control.feedback(physical, controller, sign=+1)
    poles = loop.poles()
    if np.max(np.abs(poles)) >= 1.0:
        raise SystemExit(f"the python-control loop is unstable: {np.max(np.abs(poles))}")
    np.savez(Path(folder) / "controller.npz", Ac=controller.A, Bc=controller.B,
             Cc=controller.C, Dc=controller.D, Ts=np.float64(ts),
             input_names=np.array(outputs), output_names=np.array([inputs[j] for j in loop_inputs]))
    (Path(folder) / "python_poles.json").write_text(
        json.dumps([[float(z.real), float(z.imag)] for z in poles]))
    print(f"{len(poles)} closed-loop poles, largest modulus {np.max(np.abs(poles)):.9f}")


if __name__ == "__main__":
    main(sys.argv[1])
