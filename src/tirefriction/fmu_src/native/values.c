/* The helpers model.h declares for the FMI layer and the models alike: whether values are finite
 * and the text of a number in messages (as Python's repr writes it, so that both backends say the
 * same). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"

int all_finite(const double *x, size_t n) {
    int finite = 1;
    for (size_t i = 0; i < n; i++) finite &= isfinite(x[i]) != 0;
    return finite;
}

const char *format_number(double x, char buffer[32]) {
    if (isnan(x)) return strcpy(buffer, "nan");
    for (int digits = 15; digits <= 17; digits++) {
        snprintf(buffer, 32, "%.*g", digits, x);
        if (strtod(buffer, NULL) == x) break;
    }
    if (isfinite(x) && !strpbrk(buffer, ".e")) strcat(buffer, ".0"); /* like Python's repr */
    return buffer;
}
