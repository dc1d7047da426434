/* f at the Taiji default's operating point, from C (the example of docs/interfaces.md). */
#include <stdio.h>
#include "dfacs.h"

int main(void) {
    double p[512], x[512], u[512] = {0}, w[512] = {0}, xdot[512];
    if (dfacs_np() > 512 || dfacs_nx() > 512 || dfacs_nu() > 512 || dfacs_nw() > 512) return 1;
    if (dfacs_taiji_params(p) || dfacs_nominal_state(p, x)) return 1;
    if (dfacs_rhs(0.0, x, u, w, p, xdot) != DFACS_STATUS_OK) return 1;
    const char *name;
    for (size_t i = 0; i < dfacs_nx(); i++) {
        if (dfacs_name(DFACS_VECTOR_X, i, &name) != DFACS_STATUS_OK) return 1;
        printf("d%s/dt = %.17g\n", name, xdot[i]);
    }
    return 0;
}
