/* The DFACS model from C through dfacs.h: reads test points from stdin,
 * evaluates f and the fused function at each, and prints xdot.
 *
 * Input (whitespace-separated numbers): the number of points, then per
 * point t, x (dfacs_nx()), u (dfacs_nu()), w (dfacs_nw()) and p
 * (dfacs_np()) in the layout's order. Output: per point, the NX entries of
 * f, then "fused" and the largest difference between f and the fused
 * function's xdot. Sizes come from the library, no number from the model
 * is written here. Exit status 1 on any failed call or malformed input.
 *
 *   cc -I crates/ffi/include examples/c/rhs_vectors.c target/release/libdfacs_ffi.a -lm -lpthread -ldl
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dfacs.h"

static int read_numbers(double *v, size_t n) {
    for (size_t i = 0; i < n; i++) {
        if (scanf("%lf", &v[i]) != 1) return 0;
    }
    return 1;
}

int main(void) {
    size_t nx = dfacs_nx(), nu = dfacs_nu(), nw = dfacs_nw(), np = dfacs_np();
    size_t nnz[3];
    DfacsVector by[3] = {DFACS_VECTOR_X, DFACS_VECTOR_U, DFACS_VECTOR_W};
    for (int k = 0; k < 3; k++) {
        if (dfacs_jacobian_nnz(by[k], &nnz[k]) != DFACS_STATUS_OK) return 1;
    }
    double *x = malloc(nx * sizeof *x), *u = malloc(nu * sizeof *u);
    double *w = malloc(nw * sizeof *w), *p = malloc(np * sizeof *p);
    double *xdot = malloc(nx * sizeof *xdot), *fused = malloc(nx * sizeof *fused);
    double *jx = malloc(nnz[0] * sizeof *jx), *ju = malloc(nnz[1] * sizeof *ju);
    double *jw = malloc(nnz[2] * sizeof *jw);
    if (!x || !u || !w || !p || !xdot || !fused || !jx || !ju || !jw) return 1;

    /* A null pointer is refused, not dereferenced. */
    if (dfacs_rhs(0.0, NULL, u, w, p, xdot) != DFACS_STATUS_NULL_POINTER) return 1;

    size_t points;
    if (scanf("%zu", &points) != 1) return 1;
    for (size_t k = 0; k < points; k++) {
        double t;
        if (scanf("%lf", &t) != 1 || !read_numbers(x, nx) || !read_numbers(u, nu) ||
            !read_numbers(w, nw) || !read_numbers(p, np)) {
            return 1;
        }
        if (dfacs_rhs(t, x, u, w, p, xdot) != DFACS_STATUS_OK) return 1;
        if (dfacs_rhs_and_jacobians(t, x, u, w, p, fused, jx, ju, jw) != DFACS_STATUS_OK) return 1;
        double largest = 0.0;
        for (size_t i = 0; i < nx; i++) {
            printf("%.17g%c", xdot[i], i + 1 < nx ? ' ' : '\n');
            largest = fmax(largest, fabs(fused[i] - xdot[i]));
        }
        printf("fused %.17g\n", largest);
    }
    free(x); free(u); free(w); free(p); free(xdot); free(fused);
    free(jx); free(ju); free(jw);
    return 0;
}
