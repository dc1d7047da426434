#!/usr/bin/env python3
"""Reference values for crates/physics/tests/double_double.rs, independent of the Rust code.

Requires Python >= 3.9 and mpmath 1.3.0 (``python3 -m pip install mpmath==1.3.0``).

    python3 tests/data/make_double_double_reference.py
        writes tests/data/double-double-reference.json (deterministic: seeded)
    python3 tests/data/make_double_double_reference.py --rust-constants
        prints the constants of crates/physics/src/double_double/trig.rs

Every input is given exactly: a double-double as the pair [hi, lo] of
``float.hex()`` strings (normalised: hi = RN(hi + lo)), an f64 as one such
string, integers and decimal strings as themselves. Every expected value is
given as the nearest triple-double [h, l, l2] (h = RN(y), l = RN(y - h),
l2 = RN(y - h - l), ``float.hex()``), which pins y to about 2^-159 relative,
and as a 40-significant-digit decimal string.

The rational operations (+, -, *, /, from_ratio, from_decimal, display) are
exact: Python fractions. sqrt, sin, cos and atan2 are mpmath at mp.dps = 60,
each checked against mp.dps = 100 (agreement to 10^-50 relative, or 10^-50
of 2^-53 |x| within 2^-53 |x| of a zero of sin or cos).
"""

import json
import math
import random
import sys
from fractions import Fraction
from pathlib import Path

import mpmath
from mpmath import mp, mpf

OUT = Path(__file__).with_name("double-double-reference.json")
SEED = 20240611


def two_sum(a, b):
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def hexf(v):
    return float(v).hex()


def dd_from_fraction(f):
    hi = float(f)
    lo = float(f - Fraction(hi)) if math.isfinite(hi) else 0.0
    assert hi + lo == hi
    return hi, lo


def triple(f):
    """Nearest triple-double of an exact Fraction or an mpf."""
    if isinstance(f, Fraction):
        h = float(f)
        r = f - Fraction(h)
        l = float(r)
        l2 = float(r - Fraction(l))
    else:
        h = float(f)
        r = f - h
        l = float(r)
        l2 = float(r - l)
    return [hexf(h), hexf(l), hexf(l2)]


def dec40(f):
    with mp.workdps(60):
        v = mpf(f.numerator) / f.denominator if isinstance(f, Fraction) else f
        return mpmath.nstr(v, 40, min_fixed=1, max_fixed=0)


def frac(dd):
    return Fraction(dd[0]) + Fraction(dd[1])


def mp_of(dd):
    # exact at mp.dps >= 60: hi and lo are within 2^200 of each other here
    return mpf(dd[0]) + mpf(dd[1])


def dd_json(dd):
    return [hexf(dd[0]), hexf(dd[1])]


class Gen:
    def __init__(self, seed):
        self.r = random.Random(seed)

    def dd(self, e_lo, e_hi, signed=True):
        """A random normalised double-double of magnitude 10^[e_lo, e_hi)."""
        r = self.r
        hi = 10.0 ** r.uniform(e_lo, e_hi)
        if signed and r.random() < 0.5:
            hi = -hi
        u = r.random()
        if u < 0.1:
            lo = 0.0
        else:
            lo = r.uniform(-0.5, 0.5) * math.ulp(hi)
            if u < 0.25:
                lo = math.ldexp(lo, -r.randint(1, 60))
        hi, lo = two_sum(hi, lo)
        assert hi + lo == hi
        return hi, lo

    def f64(self, e_lo, e_hi):
        return self.dd(e_lo, e_hi)[0]


def expect(y):
    return {"expect": triple(y), "decimal": dec40(y)}


# ----------------------------------------------------------------- rational


def binary_cases(g, n, op):
    cases = []
    fop = {"add": lambda a, b: a + b, "sub": lambda a, b: a - b,
           "mul": lambda a, b: a * b, "div": lambda a, b: a / b}[op]
    for i in range(n):
        kind = i % 6
        if op in ("add", "sub") and kind == 0:
            # heliocentric position plus a displacement
            x = g.dd(11.0, 11.4)
            y = g.dd(-3, 7)
        elif op in ("add", "sub") and kind in (1, 2):
            # near cancellation: y = -+x (1 + d), |d| = 2^-k
            x = g.dd(-20, 12)
            d = Fraction(1, 2 ** g.r.randint(1, 110)) * (1 if g.r.random() < 0.5 else -1)
            target = frac(x) * (1 + d)
            y = dd_from_fraction(-target if op == "add" else target)
        elif kind == 3:
            x = g.dd(11.0, 11.4)
            y = g.dd(-20, 12)
        else:
            x = g.dd(-20, 12)
            y = g.dd(-20, 12)
        cases.append({"x": dd_json(x), "y": dd_json(y), **expect(fop(frac(x), frac(y)))})
    # exact cancellation: the result must be exactly zero
    for _ in range(3):
        x = g.dd(-20, 12)
        if op in ("add", "sub"):
            y = (-x[0], -x[1]) if op == "add" else x
            cases.append({"x": dd_json(x), "y": dd_json(y), **expect(Fraction(0))})
    return cases


def mixed_cases(g, n, op):
    fop = {"add_f64": lambda a, b: a + b, "mul_f64": lambda a, b: a * b,
           "div_f64": lambda a, b: a / b}[op]
    cases = []
    for i in range(n):
        x = g.dd(11.0, 11.4) if i % 4 == 0 else g.dd(-20, 12)
        if op == "add_f64" and i % 4 == 1:
            y = -float(frac(x) * (1 + Fraction(1, 2 ** g.r.randint(1, 50))))
        else:
            y = g.f64(-20, 12)
        cases.append({"x": dd_json(x), "y": hexf(y), **expect(fop(frac(x), Fraction(y)))})
    return cases


def ratio_cases(g, n):
    cases = []
    specials = [(1, 3), (2, 7), (-1, 6), (5, 1), (1, 1), (0, 7),
                (2**63 - 1, 3), (-(2**63), 7), (1, 2**63 - 1), (-(2**63), -(2**63) + 1)]
    pairs = list(specials)
    while len(pairs) < n:
        bits = g.r.choice([8, 16, 30, 53, 62, 63])
        a = g.r.randint(-(2 ** bits) + 1, 2 ** bits - 1)
        b = g.r.randint(-(2 ** bits) + 1, 2 ** bits - 1)
        if b != 0:
            pairs.append((a, b))
    for a, b in pairs:
        cases.append({"n": a, "d": b, **expect(Fraction(a, b))})
    return cases


DOP853_LITERALS = [
    "0.526001519587677318785587544488e-01",
    "-3.36089262944694129406857109825",
    "1.0",
    "4.45031289275240888144113950566",
    "0.333333333333333333333333333333",
    "5.26001519587677318785587544488e-2",
    "-0.1225156446376204440720569753e1",
    "0.8192320648511571246570742613e-1",
]


def decimal_cases(g, n):
    cases = [{"s": s, **expect(Fraction(s))} for s in DOP853_LITERALS]
    others = ["1.5e11", "+2", "-0.0", "0", ".5", "5.", "1E+05", "1e-250", "9.999e279",
              "149597870700.000000000000000001", "000123.4500e-2",
              "123456789012345678901234567890123456789012345678901234567890"]
    cases += [{"s": s, **expect(Fraction(s))} for s in others]
    r = g.r
    while len(cases) < n:
        ndig = r.randint(1, 40)
        digits = "".join(r.choice("0123456789") for _ in range(ndig))
        if digits.strip("0") == "":
            continue
        point = r.randint(0, ndig)
        mant = digits[:point] + "." + digits[point:] if r.random() < 0.8 else digits
        if mant.startswith(".") and r.random() < 0.5:
            mant = "0" + mant
        e = r.randint(-30, 30) if r.random() < 0.85 else r.randint(-250, 250)
        s = mant + (r.choice("eE") + str(e) if r.random() < 0.8 else "")
        if r.random() < 0.3:
            s = r.choice("+-") + s
        if mant in (".", ""):
            continue
        v = Fraction(s)
        if v != 0 and not (1e-280 < abs(v) < 1e280):
            continue
        cases.append({"s": s, **expect(v)})
    return cases


def digits34(f):
    """The exact value rounded to 34 significant digits (ties to even), in
    the Rust `{:.33}` form d.ddd...e<exp>."""
    neg = f < 0
    f = abs(f)
    e = 0
    # 10^33 <= f 10^(33 - e) < 10^34
    e = math.floor(math.log10(f))
    while True:
        scaled = f * Fraction(10) ** (33 - e)
        if scaled >= 10 ** 34:
            e += 1
        elif scaled < 10 ** 33:
            e -= 1
        else:
            break
    q, rem = divmod(scaled.numerator, scaled.denominator)
    twice = 2 * rem
    if twice > scaled.denominator or (twice == scaled.denominator and q % 2 == 1):
        q += 1
    if q == 10 ** 34:
        q //= 10
        e += 1
    s = str(q)
    return ("-" if neg else "") + s[0] + "." + s[1:] + "e" + str(e)


def display_cases(g, n):
    cases = []
    for i in range(n):
        x = g.dd(-300, 300) if i % 3 == 0 else g.dd(-20, 12)
        cases.append({"x": dd_json(x), "digits34": digits34(frac(x))})
    return cases


# ------------------------------------------------------------ transcendental


def checked(fn, *args):
    """fn at dps 60, confirmed at dps 100."""
    with mp.workdps(60):
        a = fn(*[mp_of(v) if isinstance(v, tuple) else v for v in args])
    with mp.workdps(100):
        b = fn(*[mp_of(v) if isinstance(v, tuple) else v for v in args])
        return a, b


def sqrt_cases(g, n):
    cases = []
    for i in range(n):
        kind = i % 4
        if kind == 0:
            # squared heliocentric distance
            r = g.dd(11.0, 11.4)
            x = dd_from_fraction(frac(r) ** 2)
        elif kind == 1:
            r = g.dd(-10, 6)
            x = dd_from_fraction(frac(r) ** 2)
        else:
            x = g.dd(-20, 24, signed=False)
        with mp.workdps(100):
            b = mpmath.sqrt(mp_of(x))
        with mp.workdps(60):
            a = mpmath.sqrt(mp_of(x))
            assert abs(a - b) <= abs(b) * mpf(10) ** -50
            cases.append({"x": dd_json(x), **expect(a)})
    return cases


def sincos_arguments(g, n):
    args = []
    r = g.r
    for i in range(n):
        kind = i % 5
        if kind == 0:
            x = dd_from_fraction(Fraction(r.uniform(-1e3, 1e3)) + Fraction(r.uniform(-0.5, 0.5) * 1e-13))
        elif kind == 1:
            x = g.dd(-20, 0)
        elif kind == 2:
            # mean motion times time: n = 2e-7 rad/s, t up to 3.2e7 s
            nn = Fraction(r.uniform(1.99e-7, 2.01e-7))
            t = Fraction(r.uniform(0, 3.2e7))
            x = dd_from_fraction(nn * t)
        elif kind == 3:
            # the double-double nearest k pi/2: near a zero of sin or cos
            k = r.randint(-640, 640)
            with mp.workdps(80):
                v = k * mp.pi / 2 + mpf(r.uniform(-1, 1)) * mpf(2) ** -r.randint(40, 120)
                x = (float(v), float(v - float(v)))
            x = two_sum(*x)
        else:
            # near the table boundaries (2k+1) pi/32 and multiples of pi/16
            k = r.randint(-200, 200)
            with mp.workdps(80):
                v = k * mp.pi / 32 + mpf(r.uniform(-1, 1)) * mpf(2) ** -r.randint(20, 60)
                x = two_sum(float(v), float(v - float(v)))
        assert x[0] + x[1] == x[0]
        args.append(x)
    return args


def sincos_cases(g, n):
    cases = []
    for x in sincos_arguments(g, n):
        case = {"x": dd_json(x)}
        for name, fn in (("sin", mpmath.sin), ("cos", mpmath.cos)):
            a, b = checked(fn, x)
            with mp.workdps(100):
                scale = max(abs(b), abs(mp_of(x)) * mpf(2) ** -53)
                assert abs(a - b) <= scale * mpf(10) ** -50, (x, name)
            with mp.workdps(60):
                case[name] = triple(a)
                case[name + "_decimal"] = dec40(a)
        cases.append(case)
    return cases


def atan2_cases(g, n):
    cases = []
    r = g.r
    for i in range(n):
        kind = i % 6
        if kind == 0:
            y, x = g.dd(-20, 12), g.dd(-20, 12)
        elif kind == 1:
            # small angles
            x = g.dd(-3, 12)
            y = dd_from_fraction(frac(x) * Fraction(10.0 ** r.uniform(-20, -3)) * r.choice([-1, 1]))
        elif kind == 2:
            # near +-pi: x < 0, |y| << |x|
            x = g.dd(-3, 12, signed=False)
            x = (-x[0], -x[1])
            y = dd_from_fraction(frac(x) * Fraction(10.0 ** r.uniform(-20, -1)) * r.choice([-1, 1]))
        elif kind == 3:
            # near +-pi/2
            y = g.dd(-3, 12)
            x = dd_from_fraction(frac(y) * Fraction(10.0 ** r.uniform(-20, -1)) * r.choice([-1, 1]))
        else:
            y, x = g.dd(-1, 1), g.dd(-1, 1)
        a, b = checked(mpmath.atan2, y, x)
        with mp.workdps(60):
            assert abs(a - b) <= abs(b) * mpf(10) ** -50
            cases.append({"y": dd_json(y), "x": dd_json(x), **expect(a)})
    return cases


# ------------------------------------------------------------------ output


def rust_constants():
    mp.prec = 600
    import struct

    def bits(v):
        return "0x%016x" % struct.unpack("<Q", struct.pack("<d", v))[0]

    def dd(v):
        hi = float(v)
        lo = float(v - hi)
        return "DD::from_bits(%s, %s)" % (bits(hi), bits(lo))

    print("PI:", dd(mp.pi), "TAU:", dd(2 * mp.pi), "FRAC_PI_2:", dd(mp.pi / 2))
    rest = mp.pi / 16
    parts = []
    for _ in range(4):
        p = float(rest)
        parts.append(bits(p))
        rest -= p
    print("PI_16:", parts, "remainder", float(rest))
    print("INV_PI_16:", bits(float(16 / mp.pi)))
    for j in range(1, 5):
        print("sin/cos(%d pi/16):" % j, dd(mpmath.sin(j * mp.pi / 16)), dd(mpmath.cos(j * mp.pi / 16)))
    for k in (3, 5, 7, 9, 11, 2, 4, 6, 8, 10):
        print("1/%d!:" % k, dd(1 / mpmath.factorial(k)))
    for k in (13, 15, 17, 19, 12, 14, 16, 18):
        print("1/%d!:" % k, bits(float(1 / mpmath.factorial(k))))


def main():
    if "--rust-constants" in sys.argv:
        rust_constants()
        return
    mp.dps = 60
    g = Gen(SEED)
    data = {
        "generator": "tests/data/make_double_double_reference.py",
        "mpmath": mpmath.__version__,
        "seed": SEED,
        "add": binary_cases(g, 300, "add"),
        "sub": binary_cases(g, 300, "sub"),
        "mul": binary_cases(g, 300, "mul"),
        "div": binary_cases(g, 300, "div"),
        "add_f64": mixed_cases(g, 100, "add_f64"),
        "mul_f64": mixed_cases(g, 100, "mul_f64"),
        "div_f64": mixed_cases(g, 100, "div_f64"),
        "sqrt": sqrt_cases(g, 300),
        "sin_cos": sincos_cases(g, 400),
        "atan2": atan2_cases(g, 300),
        "from_ratio": ratio_cases(g, 200),
        "from_decimal": decimal_cases(g, 300),
        "display": display_cases(g, 200),
    }
    text = json.dumps(data, separators=(",", ":"))
    OUT.write_text(text + "\n")
    counts = {k: len(v) for k, v in data.items() if isinstance(v, list)}
    print("wrote %s: %d bytes, %s" % (OUT, len(text) + 1, counts))


if __name__ == "__main__":
    main()
