"""Per-call cost of the dfacs package: one rhs call, and a batch of 10,000
states through dfacs.rhs and through the native loop alone (the Rust loop
over the generated rhs with its input checks), each the median of 15 rounds
of this thread's CPU time (time.thread_time: the machine's other jobs are
not counted). Run: python3 benches/python_calls.py"""

import time

import numpy as np

import dfacs
from dfacs import _dfacs


def median(f, rounds=15):
    times = []
    for _ in range(rounds):
        start = time.thread_time()
        f()
        times.append(time.thread_time() - start)
    return sorted(times)[len(times) // 2]


p = dfacs.Params.taiji()
x = dfacs.nominal_state(p)
calls = 20000
single = median(lambda: [dfacs.rhs(0.0, x, params=p) for _ in range(calls)]) / calls
xs = np.tile(x, (10000, 1))
us, ws = np.zeros((1, dfacs.NU)), np.zeros((1, dfacs.NW))
batch = median(lambda: dfacs.rhs(0.0, xs, params=p))
native = median(lambda: _dfacs.rhs(0.0, xs, us, ws, p.flat))
print(f"one dfacs.rhs call: {single * 1e6:.2f} us")
print(f"10,000 states: {batch * 1e3:.1f} ms through dfacs.rhs, {native * 1e3:.1f} ms in the native loop")
