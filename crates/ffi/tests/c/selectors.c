/* The vector selector from C as any integer (crates/ffi/tests/c_abi.rs):
   for each selector on the command line, the status of dfacs_name,
   dfacs_jacobian_nnz and dfacs_jacobian_pattern, and whether each left its
   outputs as they were ("kept") or wrote them ("written"). Out of range
   (DFACS_STATUS_OUT_OF_RANGE, 2), a selector must leave them kept. */
#include <stdio.h>
#include <stdlib.h>
#include "dfacs.h"

#define ROOM 4096

int main(int argc, char **argv) {
    static size_t colind[ROOM], row[ROOM];
    for (int a = 1; a < argc; a++) {
        DfacsVector by = (DfacsVector)strtol(argv[a], NULL, 10);
        const char *sentinel = "sentinel", *name = sentinel;
        size_t nnz = 7;
        for (size_t k = 0; k < ROOM; k++) colind[k] = row[k] = 7;
        DfacsStatus named = dfacs_name(by, 0, &name);
        DfacsStatus counted = dfacs_jacobian_nnz(by, &nnz);
        /* Not called (-1) where a count said OK but would not fit. */
        int patterned = counted == DFACS_STATUS_OK && nnz >= ROOM
                            ? -1
                            : (int)dfacs_jacobian_pattern(by, colind, row);
        int pattern_kept = 1;
        for (size_t k = 0; k < ROOM; k++) pattern_kept &= colind[k] == 7 && row[k] == 7;
        printf("%s name %d %s nnz %d %s pattern %d %s\n", argv[a], (int)named,
               name == sentinel ? "kept" : "written", (int)counted,
               nnz == 7 ? "kept" : "written", patterned,
               pattern_kept ? "kept" : "written");
    }
    return 0;
}
