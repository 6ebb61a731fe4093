/* The header compiles as strict C99 (CMake builds this file with -std=c99
 * -Wall -Wextra -pedantic -Werror) and its types have the sizes the API
 * documents. */
#include <stiffness.h>

typedef char gains_are_64_doubles[sizeof(StiffnessGains) == 64 * sizeof(double) ? 1 : -1];
typedef char mean_is_8_doubles[sizeof(StiffnessMean) == 8 * sizeof(double) ? 1 : -1];

int stiffness_header_check(void);

int stiffness_header_check(void) {
    StiffnessStatus ok = STIFFNESS_STATUS_OK;
    return (int)ok;
}
