"""Dynamic tire/road friction models (Dahl, lumped and distributed LuGre, Magic Formula) with a wheel, a
vehicle and an ABS controller, as FMI 2.0 co-simulation FMUs (pythonfmu and native C) composed via SSP."""

__version__ = "0.1.0"
