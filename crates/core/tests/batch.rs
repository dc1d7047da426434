//! The batched functions (`dfacs_generated::batch`, feature `batch`) at L =
//! 4 and 8 points: every lane of every output is the scalar function's
//! output at that lane's point, to the bit, at seeded random points near
//! and far from the operating point, t and p shared; and they allocate
//! nothing.

#[global_allocator]
static GLOBAL: dfacs_test_support::allocations::Counting =
    dfacs_test_support::allocations::Counting;
use dfacs_test_support as common;

use common::random::points;
use dfacs_core::state::{NU, NW, NX};
use dfacs_generated::batch::{self, Lanes, Width};
use dfacs_generated::{self as generated};
use dfacs_test_support::allocations::allocations_during;
use generated::rhs_and_jacobians as fused;

/// Random points per lane count; a batch shares t and p, so each batch
/// takes the first point's.
const POINTS: usize = 64;

fn lanes<const L: usize, const N: usize>(rows: &[[f64; N]]) -> [[f64; L]; N] {
    let mut soa = [[0.0; L]; N];
    for (l, row) in rows.iter().enumerate() {
        for (i, v) in row.iter().enumerate() {
            soa[i][l] = *v;
        }
    }
    soa
}

fn assert_lane<const L: usize, const N: usize>(
    got: &[[f64; L]; N],
    l: usize,
    want: &[f64; N],
    what: &str,
) {
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(
            g[l].to_bits(),
            w.to_bits(),
            "{what}[{k}] lane {l}: {} vs {w}",
            g[l]
        );
    }
}

fn check<const L: usize>(seed: u64)
where
    Lanes<L>: Width<L>,
{
    let all = points(seed, POINTS);
    for batch_points in all.chunks_exact(L) {
        let (t, p) = (batch_points[0].t, batch_points[0].params.to_flat());
        let xs: Vec<[f64; NX]> = batch_points.iter().map(|pt| pt.x).collect();
        let us: Vec<[f64; NU]> = batch_points.iter().map(|pt| pt.u).collect();
        let ws: Vec<[f64; NW]> = batch_points.iter().map(|pt| pt.w).collect();
        let (x, u, w) = (
            lanes::<L, NX>(&xs),
            lanes::<L, NU>(&us),
            lanes::<L, NW>(&ws),
        );

        let mut xdot = [[0.0; L]; NX];
        let n = allocations_during(|| batch::rhs::<L>(t, &x, &u, &w, &p, &mut xdot));
        assert_eq!(n, 0, "rhs at {L} lanes allocated");
        let mut f = Box::new((
            [[0.0; L]; NX],
            [[0.0; L]; fused::JAC_X_NNZ],
            [[0.0; L]; fused::JAC_U_NNZ],
            [[0.0; L]; fused::JAC_W_NNZ],
        ));
        let (fx, jx, ju, jw) = &mut *f;
        let n = allocations_during(|| {
            batch::rhs_and_jacobians::<L>(t, &x, &u, &w, &p, fx, jx, ju, jw);
        });
        assert_eq!(n, 0, "rhs_and_jacobians at {L} lanes allocated");

        for l in 0..L {
            let mut want = [0.0; NX];
            generated::rhs(t, &xs[l], &us[l], &ws[l], &p, &mut want);
            assert_lane(&xdot, l, &want, "rhs");
            let mut s = Box::new((
                [0.0; NX],
                [0.0; fused::JAC_X_NNZ],
                [0.0; fused::JAC_U_NNZ],
                [0.0; fused::JAC_W_NNZ],
            ));
            let (sx, sjx, sju, sjw) = &mut *s;
            fused::rhs_and_jacobians(t, &xs[l], &us[l], &ws[l], &p, sx, sjx, sju, sjw);
            assert_lane(fx, l, sx, "rhs_and_jacobians xdot");
            assert_lane(jx, l, sjx, "jac_x");
            assert_lane(ju, l, sju, "jac_u");
            assert_lane(jw, l, sjw, "jac_w");
        }
    }
}

#[test]
fn four_lanes_are_four_scalar_evaluations() {
    check::<4>(41);
}

#[test]
fn eight_lanes_are_eight_scalar_evaluations() {
    check::<8>(81);
}
