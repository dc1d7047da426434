"""CasADi's own evaluation of the generated functions (`casadi.Function`
called from Python: CasADi's virtual machine and the platform's libm, no
code generation), at the points read from stdin as JSON
{"derive": <derive folder>, "points": [{"t", "x", "u", "w", "p"}, ...]};
writes {<function>: [[bits of each nonzero] per point]} as JSON, each
double's IEEE bits as an unsigned integer. Run by tests/casadi_evaluation.rs.
"""

import json
import struct
import sys

request = json.load(sys.stdin)
sys.path.insert(0, request["derive"])
import generate  # noqa: E402  (derive/ is on the path only now)


def bits(value):
    return struct.unpack("<Q", struct.pack("<d", value))[0]


result = {}
for f, _ in generate.functions():
    per_point = []
    for pt in request["points"]:
        outputs = f(pt["t"], pt["x"], pt["u"], pt["w"], pt["p"])
        outputs = outputs if isinstance(outputs, tuple) else (outputs,)
        per_point.append([bits(v) for out in outputs for v in out.nonzeros()])
    result[f.name()] = per_point
json.dump(result, sys.stdout)
