"""A DFACS controller designed in python-control and flown by dfacs simulate.

    dfacs linearize scenarios/taiji-closed-loop.toml -o OUT
    python3 docs/python_control_lqg.py OUT scenarios/taiji-closed-loop.toml

designs, step by step in python-control, the LQG that dfacs designs itself
for `[controller] type = "lqg"` (crates/analysis/src/control/design.rs),
from the same settings: the scenario's `[controller.bandwidth]`,
`estimator_ratio` and `[controller.limits]`, and OUT/linear.npz (the
continuous reduced model, with the scenario's sensors as C and their
delays) and OUT/linear.json (the parameters, for the masses and inertias).

- Model: the 34 states the loops act on (the orbit, r_s and v_s, is left
  out: no loop input changes it); every input but TM1's electrostatic
  force (TM1 flies free); the constant term c (the frozen formation is not
  an equilibrium) as a known input. python-control's c2d (zero-order hold)
  at the model's Ts, then the computation delay and the measurement delays
  as one-sample delay systems in series.
- Regulator (dlqr): inputs scaled to accelerations by the mass or inertia
  each acts on, R = I; Q = w^4 on each measured coordinate, w the bandwidth
  of its loop, nothing on the delays: an isolated rigid loop (a double
  integrator) closes at natural frequency w with damping 0.707.
- Estimator (dlqe, the dual problem): unit white process noise on the
  scaled inputs, W = Ts B' B'^T on the plant's states (B' the continuous
  scaled input matrix), none on the delays; V = 1/(Ts (ratio w)^4) per
  measurement, which places an isolated loop's estimator at ratio times its
  bandwidth.
- Controller: the current estimator, which uses each measurement in the
  sample it is read (M = P C^T (C P C^T + V)^-1 from dlqe's covariance P),
  and the regulator, as one state-space system from y to u:
  xc[k+1] = (A - B K)(I - M C) xc + (A - B K) M y + c,
  u = -K (I - M C) xc - K M y.
  (dlqe's own gain A M is the predicting form, which waits one sample
  longer for every measurement.)

Like dfacs's LQG it has no integral action and no feed-forward of the solar
radiation pressure: with the drag-free loop at 2 rad/s the constant SRP
(7e-8 m/s^2 on the spacecraft) holds TM1 only about a/w^2 = 2e-8 m off
centre (1.7e-8 m along x over the shipped day), and the requirement judges
TM1's acceleration noise in 0.1-30 mHz, not a constant offset. The offset
grows as 1/w^2: a drag-free loop at 0.04 rad/s would sit tens of
micrometres off centre, and would need integral action or the
feed-forward; so would a loop that must hold TM1 centred to better.

It writes OUT/controller.npz in the format `[controller] type =
"state-space"` reads, OUT/controller.toml, the `[controller]` table that
flies it (the file, the computation delay, `saturation` from
`[controller.limits]`), and OUT/python_poles.json, the closed loop's poles,
which the run's controller.json (`flown`) must match. The scenario to fly
is the designed one with its `[controller]` tables replaced by
controller.toml.
"""

import json
import sys
import tomllib
from pathlib import Path
from types import SimpleNamespace

import control
import numpy as np

# The loop each measured block closes: its key in [controller.bandwidth].
LOOP_OF = {"r_M1": "drag_free", "dth_s": "spacecraft_attitude", "r_M2": "suspension",
           "dth_M1": "tm_attitude", "dth_M2": "tm_attitude", "zeta1": "oa", "zeta2": "oa"}


def actuator(block, params):
    """The [controller.limits] key of an input block and the mass or
    inertia of each of its entries, from linear.json's parameters."""
    def diagonal(matrix):
        return [matrix[k][k] for k in range(3)]

    if block == "F_T":
        return "thrust_force", [params["m_S"]] * 3
    if block == "M_T":
        return "thrust_torque", diagonal(params["J_S"])
    if block.startswith("F_E"):
        return "electrostatic_force", [params["m_M"]] * 3
    if block.startswith("M_E"):
        return "electrostatic_torque", diagonal(params["J_M"])
    if block.startswith("tau_"):
        oa = params["assemblies"][int(block.removeprefix("tau_")) - 1]
        return "oa_torque", [oa["J_OA"][2][2]]
    raise SystemExit(f"no actuator known for input block {block}")


def block_of(name, blocks):
    """The block a signal name belongs to (r_M1_2 -> r_M1, tau_1 -> tau_1)."""
    for block in sorted(blocks, key=len, reverse=True):
        if name == block or name.startswith(block + "_"):
            return block
    raise SystemExit(f"{name} is in none of {sorted(blocks)}")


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
    (the orbit, r_s and v_s, left out) and the delays, which must be the
    same for every measurement."""
    lin = np.load(Path(folder) / "linear.npz")
    states = list(lin["state_names"])
    delays = set(int(v) for v in lin["output_delay"])
    if len(delays) != 1:
        raise SystemExit("this script delays every measurement alike")
    (measurement_delay,) = delays
    return SimpleNamespace(
        lin=lin,
        inputs=[str(u) for u in lin["input_names"]],
        outputs=[str(y) for y in lin["output_names"]],
        ts=float(lin["Ts"]),
        keep=[i for i, s in enumerate(states) if not s.startswith(("r_s_", "v_s_"))],
        measurement_delay=measurement_delay,
        computation_delay=int(lin["computation_delay"]),
    )


def delayed(plant, model):
    """The sampled plant with the computation delay before it and the
    measurement delay after it, and the slice of its states that are the
    plant's (python-control's series keeps each system's states, the first
    system's first)."""
    ts = model.ts
    before = delay_system(plant.ninputs, model.computation_delay, ts)
    after = delay_system(plant.noutputs, model.measurement_delay, ts)
    return (control.series(before, plant, after),
            slice(before.nstates, before.nstates + plant.nstates))


def main(folder, scenario):
    settings = tomllib.loads(Path(scenario).read_text()).get("controller", {})
    missing = [key for key in ("bandwidth", "estimator_ratio", "limits") if key not in settings]
    if missing:
        raise SystemExit(f"{scenario}: [controller] needs {', '.join(missing)}, "
                         "as for type = \"lqg\" (scenarios/taiji-closed-loop.toml)")
    params = json.loads((Path(folder) / "linear.json").read_text())["params"]
    model = read_linear(folder)
    lin, ts, keep = model.lin, model.ts, model.keep
    groups = [str(g) for g in lin["input_group_names"]]
    # Every input but TM1's electrostatic force: TM1 flies free.
    loop_inputs = [j for j, u in enumerate(model.inputs) if not u.startswith("F_E1_")]
    blocks = [block_of(model.inputs[j], groups) for j in loop_inputs]
    # The mass or inertia of each loop input: F_T_2 is entry 1 of F_T.
    inertia = [actuator(block, params)[1][blocks[:i].count(block)]
               for i, block in enumerate(blocks)]
    a = lin["A"][np.ix_(keep, keep)]
    b = lin["B"][np.ix_(keep, loop_inputs)]
    constant = lin["c"][keep]
    c = lin["C"][:, keep]
    n_in, n_out = b.shape[1], c.shape[0]

    # Zero-order hold of [u, 1]: the last column is the constant term's
    # share of each sample; the delays hold the commands only.
    held = control.c2d(control.ss(a, np.column_stack([b, constant]), c,
                                  np.zeros((n_out, n_in + 1))), ts, method="zoh")
    plant = control.ss(held.A, held.B[:, :n_in], held.C, held.D[:, :n_in], ts)
    loop, x = delayed(plant, model)
    ad, bd, cd = loop.A, loop.B, loop.C
    n = ad.shape[0]
    affine = np.zeros(n)
    affine[x] = held.B[:, n_in]

    # Regulator: u = S u' (u' an acceleration), R = I, Q = w^4 on each
    # measured coordinate of the plant's states.
    s = np.diag(inertia)
    w = np.array([settings["bandwidth"][LOOP_OF[block_of(y, LOOP_OF)]] for y in model.outputs])
    q = np.zeros((n, n))
    q[x, x] = c.T @ np.diag(w**4) @ c
    k_scaled, _, _ = control.dlqr(ad, bd @ s, q, np.eye(n_in))
    k = s @ k_scaled

    # Estimator: W = Ts B' B'^T on the plant's states, V = 1/(Ts (ratio w)^4).
    g = np.zeros((n, n_in))
    g[x] = b @ s
    ratio = settings["estimator_ratio"]
    v = np.diag(1.0 / (ts * (ratio * w) ** 4))
    _, p, _ = control.dlqe(ad, g, cd, ts * np.eye(n_in), v)
    # The measurement update x+ = x- + M (y - C x-) from the prior covariance P.
    m = np.linalg.solve(cd @ p @ cd.T + v, cd @ p).T

    i_mc = np.eye(n) - m @ cd
    a_bk = ad - bd @ k
    controller = control.ss(a_bk @ i_mc, a_bk @ m, -k @ i_mc, -k @ m, ts)
    closed = control.feedback(loop, controller, sign=+1)
    poles = closed.poles()
    if np.max(np.abs(poles)) >= 1.0:
        raise SystemExit(f"the python-control loop is unstable: {np.max(np.abs(poles))}")

    out = Path(folder)
    np.savez(out / "controller.npz", Ac=controller.A, Bc=controller.B, Cc=controller.C,
             Dc=controller.D, cc=affine, Ts=np.float64(ts), input_names=np.array(model.outputs),
             output_names=np.array([model.inputs[j] for j in loop_inputs]))
    # Each loop input's authority, by block, from [controller.limits].
    authority = {}
    for block in blocks:
        authority.setdefault(block, []).append(settings["limits"][actuator(block, params)[0]])
    saturation = ", ".join(f"{block} = {a[0] if len(a) == 1 else a}"
                           for block, a in authority.items())
    (out / "controller.toml").write_text(
        '[controller]\ntype = "state-space"\nfile = "controller.npz"\n'
        f"computation_delay = {model.computation_delay}\nsaturation = {{ {saturation} }}\n")
    (out / "python_poles.json").write_text(
        json.dumps([[float(z.real), float(z.imag)] for z in poles]))
    print(f"{len(poles)} closed-loop poles, largest modulus {np.max(np.abs(poles)):.9f}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        raise SystemExit("usage: python3 docs/python_control_lqg.py LINEARIZE_DIR SCENARIO.toml")
    main(sys.argv[1], sys.argv[2])
