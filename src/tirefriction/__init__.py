"""Dynamic tire/road friction models (Dahl, lumped and distributed LuGre) for co-simulation."""
__version__ = "0.1.0"
