"""Road presets: the Burckhardt friction curves, braking mu(s) = c1*(1 - exp(-c2*s)) - c3*s, s in [0, 1].

Source: M. Burckhardt, Fahrwerktechnik: Radschlupf-Regelsysteme, Vogel, Wuerzburg 1993, as
tabulated by U. Kiencke and L. Nielsen, Automotive Control Systems, Springer 2000 (2nd ed. 2005),
Table 7.1.  The curves do not depend on the speed.
"""

import math
from typing import NamedTuple


class Road(NamedTuple):
    c1: float
    c2: float
    c3: float

    def mu(self, slip: float) -> float:
        """|F|/Fn at the braking slip s in [0, 1]."""
        return self.c1 * -math.expm1(-self.c2 * slip) - self.c3 * slip

    def peak(self) -> tuple[float, float]:
        """(slip at the peak, mu_peak): where c1*c2*exp(-c2*s) = c3, or s = 1."""
        slip = min(math.log(self.c1 * self.c2 / self.c3) / self.c2, 1.0) if self.c3 > 0.0 else 1.0
        return slip, self.mu(slip)


ROADS = {
    "dry-asphalt": Road(1.2801, 23.99, 0.52),
    "wet-asphalt": Road(0.857, 33.822, 0.347),
    "dry-concrete": Road(1.1973, 25.168, 0.5373),
    "dry-cobblestone": Road(1.3713, 6.4565, 0.6691),
    "wet-cobblestone": Road(0.4004, 33.708, 0.1204),
    "snow": Road(0.1946, 94.129, 0.0646),
    "ice": Road(0.05, 306.39, 0.0),
}
