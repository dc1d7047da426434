//! The double-double type against an independent reference
//! (`tests/data/double-double-reference.json`, written by
//! `tests/data/make_double_double_reference.py`: exact fractions for the
//! rational operations, mpmath at 60 digits for sqrt, sin, cos, atan2),
//! plus special values and round trips.
//!
//! The error of a result is measured exactly: the expected value is a
//! triple-double (about 2^-159 relative), and `got - expected` is summed as
//! a floating-point expansion (Shewchuk), independently of the type tested.
//! `cargo test --release -p dfacs-physics --test double_double -- --nocapture` prints the
//! worst error per operation, also in units of `u^2 = 2^-106`.
#![allow(
    clippy::panic,
    clippy::unwrap_used,
    reason = "a test fails by panicking, with what broke"
)]

use dfacs_physics::Real;
use dfacs_physics::double_double::DoubleDouble as DD;
use serde::Deserialize;

const PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/data/double-double-reference.json"
);

/// 2^-103: 31 significant digits, the acceptance bound of every operation.
const BOUND: f64 = f64::from_bits((1023 - 103) << 52);
/// u^2 = 2^-106, the unit of the report.
const U2: f64 = f64::from_bits((1023 - 106) << 52);
/// 2^-53: below `2^-53 |x|` sin and cos are measured against that floor.
const U: f64 = f64::from_bits((1023 - 53) << 52);

type Pair = [String; 2];
type Triple = [String; 3];

#[derive(Deserialize)]
struct Binary {
    x: Pair,
    y: Pair,
    expect: Triple,
    decimal: String,
}

#[derive(Deserialize)]
struct Mixed {
    x: Pair,
    y: String,
    expect: Triple,
}

#[derive(Deserialize)]
struct Unary {
    x: Pair,
    expect: Triple,
}

#[derive(Deserialize)]
struct SinCos {
    x: Pair,
    sin: Triple,
    cos: Triple,
}

#[derive(Deserialize)]
struct Atan2 {
    y: Pair,
    x: Pair,
    expect: Triple,
}

#[derive(Deserialize)]
struct Ratio {
    n: i64,
    d: i64,
    expect: Triple,
}

#[derive(Deserialize)]
struct Decimal {
    s: String,
    expect: Triple,
}

#[derive(Deserialize)]
struct Display {
    x: Pair,
    digits34: String,
}

#[derive(Deserialize)]
struct Reference {
    mpmath: String,
    add: Vec<Binary>,
    sub: Vec<Binary>,
    mul: Vec<Binary>,
    div: Vec<Binary>,
    add_f64: Vec<Mixed>,
    mul_f64: Vec<Mixed>,
    div_f64: Vec<Mixed>,
    sqrt: Vec<Unary>,
    sin_cos: Vec<SinCos>,
    atan2: Vec<Atan2>,
    from_ratio: Vec<Ratio>,
    from_decimal: Vec<Decimal>,
    display: Vec<Display>,
}

fn load() -> Reference {
    let text = std::fs::read_to_string(PATH).unwrap_or_else(|e| panic!("reading {PATH}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("parsing {PATH}: {e}"))
}

/// Python's `float.hex()` form, exactly: `[-]0x1.<13 hex>p<exp>`,
/// `[-]0x0.<hex>p-1022` (subnormal), `0x0.0p+0`, `inf`, `nan`.
fn hexf(s: &str) -> f64 {
    match s {
        "inf" => return f64::INFINITY,
        "-inf" => return f64::NEG_INFINITY,
        "nan" => return f64::NAN,
        _ => {}
    }
    let (sign, t) = match s.strip_prefix('-') {
        Some(t) => (1_u64 << 63, t),
        None => (0, s),
    };
    let t = t
        .strip_prefix("0x")
        .unwrap_or_else(|| panic!("hex float {s}"));
    let (mant, exp) = t.split_once('p').unwrap_or_else(|| panic!("hex float {s}"));
    let exp: i64 = exp.parse().unwrap_or_else(|_| panic!("hex float {s}"));
    let (lead, frac) = mant.split_once('.').unwrap_or((mant, ""));
    assert!(frac.len() <= 13, "hex float {s}");
    let frac = u64::from_str_radix(&format!("{frac:0<13}"), 16).unwrap_or_else(|_| panic!("{s}"));
    let bits = match lead {
        "1" => {
            let biased = exp + 1023;
            assert!((1..=2046).contains(&biased), "hex float {s}");
            (u64::try_from(biased).unwrap() << 52) | frac
        }
        "0" => {
            assert!(frac == 0 || exp == -1022, "hex float {s}");
            frac
        }
        _ => panic!("hex float {s}"),
    };
    f64::from_bits(sign | bits)
}

/// The exact input pair (asserting it is normalised).
fn dd(p: &Pair) -> DD {
    let (hi, lo) = (hexf(&p[0]), hexf(&p[1]));
    let x = DD::new(hi, lo);
    assert_eq!((x.hi(), x.lo()), (hi, lo), "input {p:?} not normalised");
    x
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `sum(xs)` to about 1 ulp: Shewchuk's Grow-Expansion, then the
/// non-overlapping components added from the smallest.
fn exact_sum(xs: &[f64]) -> f64 {
    let mut e: Vec<f64> = Vec::new();
    for &x in xs {
        let mut q = x;
        let mut h = Vec::with_capacity(e.len() + 1);
        for &c in &e {
            let (s, err) = two_sum(q, c);
            if err != 0.0 {
                h.push(err);
            }
            q = s;
        }
        h.push(q);
        e = h;
    }
    e.iter().sum()
}

/// `|got - want| / scale` exactly (0 where both are exactly zero).
fn error(got: DD, want: &Triple, scale: f64) -> f64 {
    let w: Vec<f64> = want.iter().map(|s| hexf(s)).collect();
    let diff = exact_sum(&[got.hi(), got.lo(), -w[0], -w[1], -w[2]]).abs();
    if diff == 0.0 {
        0.0
    } else if scale == 0.0 || !diff.is_finite() {
        f64::INFINITY
    } else {
        diff / scale
    }
}

fn magnitude(want: &Triple) -> f64 {
    hexf(&want[0]).abs()
}

/// The worst error of one operation over its cases.
struct Worst {
    op: &'static str,
    cases: usize,
    worst: f64,
    at: String,
}

impl Worst {
    fn new(op: &'static str) -> Self {
        Worst {
            op,
            cases: 0,
            worst: 0.0,
            at: String::new(),
        }
    }
    fn see(&mut self, e: f64, what: impl FnOnce() -> String) {
        self.cases += 1;
        if e > self.worst || e.is_nan() {
            self.worst = e;
            self.at = what();
        }
    }
}

fn report(rows: &[Worst]) {
    println!(
        "{:<14} {:>5} {:>12} {:>8}  worst case",
        "operation", "cases", "worst rel", "in u^2"
    );
    for r in rows {
        println!(
            "{:<14} {:>5} {:>12.3e} {:>8.3}  {}",
            r.op,
            r.cases,
            r.worst,
            r.worst / U2,
            r.at
        );
    }
    let failed: Vec<&str> = rows
        .iter()
        .filter(|r| r.worst.is_nan() || r.worst > BOUND)
        .map(|r| r.op)
        .collect();
    assert!(failed.is_empty(), "above 2^-103: {failed:?}");
}

#[test]
fn every_operation_within_2_pow_minus_103_of_the_reference() {
    let r = load();
    println!("reference from mpmath {}", r.mpmath);
    let mut rows = Vec::new();

    type Op = fn(DD, DD) -> DD;
    let binary: [(&'static str, &Vec<Binary>, Op); 4] = [
        ("add", &r.add, |x, y| x + y),
        ("sub", &r.sub, |x, y| x - y),
        ("mul", &r.mul, |x, y| x * y),
        ("div", &r.div, |x, y| x / y),
    ];
    for (name, cases, op) in binary {
        let mut w = Worst::new(name);
        for (i, c) in cases.iter().enumerate() {
            let got = op(dd(&c.x), dd(&c.y));
            let e = error(got, &c.expect, magnitude(&c.expect));
            w.see(e, || {
                format!("#{i}: x {:?} y {:?} -> {got} want {}", c.x, c.y, c.decimal)
            });
        }
        rows.push(w);
    }

    type MixedOp = fn(DD, f64) -> DD;
    let mixed: [(&'static str, &Vec<Mixed>, MixedOp); 3] = [
        ("add_f64", &r.add_f64, |x, y| x + y),
        ("mul_f64", &r.mul_f64, |x, y| x * y),
        ("div_f64", &r.div_f64, |x, y| x / y),
    ];
    for (name, cases, op) in mixed {
        let mut w = Worst::new(name);
        for (i, c) in cases.iter().enumerate() {
            let got = op(dd(&c.x), hexf(&c.y));
            let e = error(got, &c.expect, magnitude(&c.expect));
            w.see(e, || format!("#{i}: x {:?} y {}", c.x, c.y));
        }
        rows.push(w);
    }

    let mut w = Worst::new("sqrt");
    for (i, c) in r.sqrt.iter().enumerate() {
        let got = dd(&c.x).sqrt();
        w.see(error(got, &c.expect, magnitude(&c.expect)), || {
            format!("#{i}: x {:?}", c.x)
        });
    }
    rows.push(w);

    // sin and cos: relative error, except that within 2^-53 |x| of a zero
    // the error is measured against 2^-53 |x| (the argument itself is only
    // a double-double: it carries about 2^-106 |x| of its own, which sin
    // turns into that much absolute error).
    let (mut ws, mut wc, mut wsc) = (
        Worst::new("sin"),
        Worst::new("cos"),
        Worst::new("sin_cos=sin,cos"),
    );
    for (i, c) in r.sin_cos.iter().enumerate() {
        let x = dd(&c.x);
        let floor = U * x.hi().abs();
        let (s, co) = (x.sin(), x.cos());
        ws.see(error(s, &c.sin, magnitude(&c.sin).max(floor)), || {
            format!("#{i}: x {:?} -> {s}", c.x)
        });
        wc.see(error(co, &c.cos, magnitude(&c.cos).max(floor)), || {
            format!("#{i}: x {:?} -> {co}", c.x)
        });
        let same = x.sin_cos() == (s, co);
        wsc.see(if same { 0.0 } else { f64::INFINITY }, || format!("#{i}"));
    }
    rows.extend([ws, wc, wsc]);

    let mut w = Worst::new("atan2");
    for (i, c) in r.atan2.iter().enumerate() {
        let got = dd(&c.y).atan2(dd(&c.x));
        w.see(error(got, &c.expect, magnitude(&c.expect)), || {
            format!("#{i}: y {:?} x {:?} -> {got}", c.y, c.x)
        });
    }
    rows.push(w);

    let mut w = Worst::new("from_ratio");
    for c in &r.from_ratio {
        let got = DD::from_ratio(c.n, c.d);
        let scale = magnitude(&c.expect);
        w.see(error(got, &c.expect, scale), || {
            format!("{} / {}", c.n, c.d)
        });
        assert_eq!(<DD as Real>::ratio(c.n, c.d), got);
    }
    rows.push(w);

    let mut w = Worst::new("from_decimal");
    for c in &r.from_decimal {
        let got = DD::from_decimal(&c.s).unwrap_or_else(|| panic!("{:?} did not parse", c.s));
        w.see(error(got, &c.expect, magnitude(&c.expect)), || {
            format!("{:?} -> {got}", c.s)
        });
    }
    rows.push(w);

    // The 40-digit decimal strings agree with the pairs (a check of the
    // reference file itself, through the parser just tested).
    for c in r.add.iter().chain(&r.mul).chain(&r.div) {
        let v = DD::from_decimal(&c.decimal).unwrap();
        let e = error(v, &c.expect, magnitude(&c.expect));
        assert!(e <= BOUND, "decimal {} vs {:?}: {e:e}", c.decimal, c.expect);
    }

    report(&rows);
}

#[test]
fn display_is_correctly_rounded_and_reads_back() {
    let r = load();
    let mut worst_trip: f64 = 0.0;
    for c in &r.display {
        let x = dd(&c.x);
        assert_eq!(format!("{x:.33}"), c.digits34, "{:?}", c.x);
        let shortest = x.to_string();
        let back = DD::from_decimal(&shortest).unwrap();
        let e = exact_sum(&[back.hi(), back.lo(), -x.hi(), -x.lo()]).abs() / x.hi().abs();
        worst_trip = worst_trip.max(e);
        // 34 digits leave 5e-34 of the value, the read-back one rounding.
        assert!(
            e <= 2.0 * U2,
            "{shortest} read back as {back:?}, {x:?}: {e:e}"
        );
    }
    println!(
        "display -> from_decimal: worst {worst_trip:.3e} ({:.3} u^2)",
        worst_trip / U2
    );
}

/// A deterministic generator for the property tests (splitmix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    #[allow(clippy::cast_precision_loss)]
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1_u64 << 53) as f64
    }
    /// A random normalised double-double of magnitude 10^[lo, hi).
    fn dd(&mut self, lo: f64, hi: f64) -> DD {
        let m = 10_f64.powf(lo + (hi - lo) * self.unit());
        let m = if self.next().is_multiple_of(2) { m } else { -m };
        let ulp = f64::from_bits(m.abs().to_bits() + 1) - m.abs();
        DD::new(m, (self.unit() - 0.5) * ulp)
    }
}

#[test]
fn display_round_trips_over_the_range() {
    let mut rng = Rng(7);
    let mut worst: f64 = 0.0;
    for i in 0..20_000 {
        let x = if i % 2 == 0 {
            rng.dd(-20.0, 12.0)
        } else {
            rng.dd(-290.0, 300.0)
        };
        let s = x.to_string();
        let back = DD::from_decimal(&s).unwrap();
        let e = exact_sum(&[back.hi(), back.lo(), -x.hi(), -x.lo()]).abs() / x.hi().abs();
        worst = worst.max(e);
        assert!(e <= 2.0 * U2, "{s} read back as {back:?}, {x:?}: {e:e}");
        let full: DD = format!("{x:.33}").parse().unwrap();
        let e = exact_sum(&[full.hi(), full.lo(), -x.hi(), -x.lo()]).abs() / x.hi().abs();
        assert!(e <= 2.0 * U2, "{x:.33}: {e:e}");
    }
    println!(
        "20000 random round trips: worst {worst:.3e} ({:.3} u^2)",
        worst / U2
    );
}

#[test]
fn display_forms() {
    let cases: [(DD, &str); 11] = [
        (DD::ZERO, "0e0"),
        (-DD::ZERO, "-0e0"),
        (DD::ONE, "1e0"),
        (DD::from_f64(-2.5), "-2.5e0"),
        (DD::from_f64(1.5e11), "1.5e11"),
        (
            DD::from_f64(1e-300),
            "1.0000000000000000250590918352088e-300",
        ),
        (DD::INFINITY, "inf"),
        (DD::NEG_INFINITY, "-inf"),
        (DD::NAN, "NaN"),
        (DD::from_decimal("0.1").unwrap(), "1e-1"),
        (
            DD::from_decimal("-3.36089262944694129406857109825").unwrap(),
            "-3.36089262944694129406857109825e0",
        ),
    ];
    for (x, want) in cases {
        assert_eq!(x.to_string(), want, "{x:?}");
    }
    assert_eq!(format!("{:.3}", DD::PI), "3.142e0");
    assert_eq!(format!("{:.0}", DD::from_f64(9.6)), "1e1");
    assert_eq!(format!("{:>8}", DD::ONE), "     1e0");
    // the exact value of the pair (pi + 2.99e-33), not pi
    assert_eq!(
        format!("{:.40}", DD::PI),
        "3.1415926535897932384626433832795058789670e0"
    );
    // 32 digits read back to the same pair
    assert_eq!(DD::PI.to_string(), "3.1415926535897932384626433832795e0");
}

#[test]
fn parse_rejects_what_is_not_a_decimal() {
    for s in [
        "", "+", "-", ".", "e5", "1e", "1e+", "1.2.3", " 1", "1 ", "0x10", "1_000", "--1", "1e5.0",
        "in", "nan1", "1,5",
    ] {
        assert_eq!(DD::from_decimal(s), None, "{s:?}");
        assert!(s.parse::<DD>().is_err());
    }
    let ok = [
        ("1", 1.0),
        ("+1.", 1.0),
        (".25", 0.25),
        ("-0.0", -0.0),
        ("1E3", 1e3),
        ("1e+3", 1e3),
        ("2.5e-3", 2.5e-3),
        ("INF", f64::INFINITY),
        ("-infinity", f64::NEG_INFINITY),
        ("1e400", f64::INFINITY),
        ("1e-400", 0.0),
        ("1e99999999999999999999", f64::INFINITY),
        ("0e99999999999999999999", 0.0),
    ];
    for (s, v) in ok {
        let x = DD::from_decimal(s).unwrap();
        assert_eq!(x.hi(), v, "{s}");
        assert_eq!(x.hi().is_sign_negative(), v.is_sign_negative(), "{s}");
    }
    assert!(DD::from_decimal("NaN").unwrap().is_nan());
    // Far more digits than kept: rounded at the 38th significant digit.
    let long = format!("0.{}", "3".repeat(500));
    let third = DD::from_decimal(&long).unwrap();
    let e = (third - DD::from_ratio(1, 3)).abs().hi() * 3.0;
    assert!(e <= BOUND, "{e:e}");
}

#[test]
fn constants_are_the_nearest_pairs() {
    let pi = "3.14159265358979323846264338327950288419716939937510582097494459";
    for (c, s, scale) in [
        (DD::PI, pi, 1.0),
        (DD::TAU, pi, 2.0),
        (DD::FRAC_PI_2, pi, 0.5),
    ] {
        assert_eq!(c.hi() + c.lo(), c.hi());
        let want = DD::from_decimal(s).unwrap() * scale;
        let e = (c - want).abs().hi() / c.hi();
        assert!(e <= 2.0 * U2, "{c:?}: {e:e}");
    }
    // sin(PI) = -(PI - pi): the pair is pi + 2.9947698097183e-33.
    let s = DD::PI.sin();
    assert!((s.hi() + 2.994_769_809_718_3e-33).abs() < 1e-45, "{s:?}");
}

#[test]
fn special_values_propagate() {
    let (inf, nan, zero, one) = (DD::INFINITY, DD::NAN, DD::ZERO, DD::ONE);
    let neg_zero = -zero;
    let is_neg_zero = |x: DD| x.hi() == 0.0 && x.hi().is_sign_negative();
    let is_pos_zero = |x: DD| x.hi() == 0.0 && !x.hi().is_sign_negative();
    // signed zeros as in IEEE 754
    assert!(is_pos_zero(zero + zero));
    assert!(is_neg_zero(neg_zero + neg_zero));
    assert!(is_pos_zero(zero + neg_zero));
    assert!(is_pos_zero(one - one));
    assert!(is_neg_zero(neg_zero * one));
    assert!(is_neg_zero(one * neg_zero));
    assert!(is_neg_zero(neg_zero * 3.0));
    assert!(is_neg_zero(neg_zero / one));
    assert!(is_neg_zero(one / DD::NEG_INFINITY));
    assert!(is_neg_zero(neg_zero.sqrt()));
    assert!(is_neg_zero(neg_zero.sin()));
    assert!(is_pos_zero(neg_zero.abs()));
    assert_eq!(neg_zero.cos(), one);
    // infinities and NaN
    assert_eq!(inf + one, inf);
    assert_eq!(one - inf, DD::NEG_INFINITY);
    assert_eq!(inf * DD::from_f64(-2.0), DD::NEG_INFINITY);
    assert_eq!(inf + 1.0, inf);
    assert_eq!(inf * 2.0, inf);
    assert_eq!(one / zero, inf);
    assert_eq!(-one / zero, DD::NEG_INFINITY);
    assert_eq!(one / neg_zero, DD::NEG_INFINITY);
    assert_eq!(one / inf, zero);
    assert_eq!(inf.sqrt(), inf);
    for v in [
        inf - inf,
        inf * zero,
        zero / zero,
        inf / inf,
        DD::from_f64(-1.0).sqrt(),
        inf.sin(),
        inf.cos(),
        nan + one,
        nan * one,
        one / nan,
        nan.sqrt(),
        nan.sin(),
        DD::from_f64(1e300).sin(),
        nan.atan2(one),
        DD::from_ratio(0, 0),
    ] {
        assert!(v.is_nan(), "{v:?}");
        assert_eq!(v.lo(), 0.0);
    }
    assert_eq!(DD::from_ratio(1, 0), inf);
    assert_eq!(DD::from_ratio(-1, 0), DD::NEG_INFINITY);
    // overflow gives infinity, not NaN
    let big = DD::from_f64(f64::MAX);
    assert_eq!(big + big, inf);
    assert_eq!(big * 2.0, inf);
    assert_eq!(big * DD::from_f64(1.5), inf);
    assert_eq!(big / DD::from_f64(0.5), inf);
    assert_eq!(DD::from_f64(-1e300) * DD::from_f64(1e300), DD::NEG_INFINITY);
    // huge and tiny operands keep full precision
    for (a, b) in [
        (1e305, 1e-10),
        (1.7e308, 0.9),
        (3e-280, 7e-10),
        (1e200, 1e100),
    ] {
        let p = a * b;
        let want = DD::new(p, a.mul_add(b, -p));
        assert_eq!(DD::from_f64(a) * DD::from_f64(b), want, "{a:e} * {b:e}");
        assert_eq!(DD::from_f64(a) * b, want, "{a:e} * {b:e}");
        // and the quotient back
        let q = want / DD::from_f64(b);
        assert!((q - DD::from_f64(a)).abs().hi() <= 2.0 * U2 * a, "{q:?}");
    }
    let tiny = DD::from_f64(1e-200);
    assert!(is_pos_zero(tiny * tiny));
    assert!(is_neg_zero(-tiny * tiny));
    // near the top of the range (Veltkamp's split overflows without FMA)
    let x = DD::new(1.0e305, 1.0e288);
    let y = x / DD::from_f64(1e-3);
    assert!(y.is_finite() && y.hi() > 9.9e307);
    let r = ((y * DD::from_f64(1e-3) - x) / x).abs();
    assert!(r.hi() <= 4.0 * U2, "{r:?}");
    for v in [1e300, 2.5e-280, 1.7e308] {
        let v = DD::from_f64(v);
        let s = v.sqrt();
        let r = ((s.square() - v) / v).abs();
        assert!(r.hi() <= 4.0 * U2, "{v:?}: {r:?}");
    }
    // to_f64 and the accessors
    let x = DD::new(1.0, 1e-20);
    assert_eq!((x.hi(), x.lo(), x.to_f64()), (1.0, 1e-20, 1.0));
    assert_eq!(DD::new(1e-20, 1.0).hi(), 1.0);
    assert!(!DD::new(f64::INFINITY, 1.0).is_finite());
    assert_eq!(DD::new(f64::INFINITY, 1.0).lo(), 0.0);
}

#[test]
fn atan2_special_cases_follow_f64() {
    let vals = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e-310,
        -3e300,
    ];
    for &y in &vals {
        for &x in &vals {
            let got = DD::from_f64(y).atan2(DD::from_f64(x));
            let want = y.atan2(x);
            assert_eq!(got.hi(), want, "atan2({y}, {x}) = {got:?}");
            assert_eq!(
                got.hi().is_sign_negative(),
                want.is_sign_negative(),
                "atan2({y}, {x})"
            );
        }
    }
    assert_eq!(DD::ONE.atan2(DD::ZERO), DD::FRAC_PI_2);
    assert_eq!(DD::ZERO.atan2(-DD::ONE), DD::PI);
    let quarter = DD::ONE.atan2(DD::ONE) * 4.0;
    assert!((quarter - DD::PI).abs().hi() <= 4.0 * U2, "{quarter:?}");
}

#[test]
fn order_agrees_with_the_value() {
    let mut rng = Rng(11);
    for _ in 0..20_000 {
        let x = rng.dd(-3.0, 3.0);
        // y close to x, often with the same leading part
        let y = if rng.next().is_multiple_of(2) {
            DD::new(x.hi(), x.lo() * (rng.unit() * 2.0 - 0.5))
        } else {
            rng.dd(-3.0, 3.0)
        };
        let d = x - y;
        let want = if d.hi() == 0.0 {
            core::cmp::Ordering::Equal
        } else if d.hi() < 0.0 {
            core::cmp::Ordering::Less
        } else {
            core::cmp::Ordering::Greater
        };
        assert_eq!(x.partial_cmp(&y), Some(want), "{x:?} {y:?}");
        assert_eq!(x == y, want == core::cmp::Ordering::Equal);
    }
    assert_eq!(DD::NAN.partial_cmp(&DD::ONE), None);
    assert!(DD::ZERO == -DD::ZERO);
}

#[test]
fn identities_over_random_values() {
    let mut rng = Rng(3);
    let mut worst: f64 = 0.0;
    for _ in 0..20_000 {
        let x = rng.dd(-10.0, 10.0);
        let y = rng.dd(-10.0, 10.0);
        // (x + y) - y, x * y / y, sqrt(x^2), sin^2 + cos^2
        for (got, want) in [
            ((x * y) / y, x),
            (x.abs().sqrt().square(), x.abs()),
            ((x / y) * y, x),
        ] {
            let e = (got - want).abs().hi() / want.abs().hi();
            worst = worst.max(e);
        }
        let a = rng.dd(-3.0, 3.0);
        let (s, c) = a.sin_cos();
        let one = s.square() + c.square();
        worst = worst.max((one - 1.0).abs().hi());
    }
    println!("identities: worst {worst:.3e} ({:.3} u^2)", worst / U2);
    assert!(worst <= 2.0 * BOUND);
}

/// The trait as generic code sees it.
#[test]
fn real_trait() {
    fn hypot<T: Real>(a: T, b: T) -> T {
        (a * a + b * b).sqrt()
    }
    let h = hypot(DD::from_f64(3.0), DD::from_f64(4.0));
    assert_eq!(h, DD::from_f64(5.0));
    let third: DD = Real::ratio(1, 3);
    assert!((third * 3.0 - 1.0).abs().hi() <= U2);
    assert_eq!(<DD as Real>::abs(DD::from_f64(-2.0)), DD::from_f64(2.0));
    let (s, c) = <DD as Real>::sin_cos(DD::ONE);
    assert_eq!((s, c), (DD::ONE.sin(), DD::ONE.cos()));
    assert_eq!(<DD as num_traits::Zero>::zero(), DD::ZERO);
    assert_eq!(Real::to_f64(DD::new(0.1, 1e-18)), 0.1);
    assert_eq!(<f64 as Real>::abs(-0.0).to_bits(), 0);
}
