"""The C sources of the native FMUs (native/: the shared FMI 2.0 layer and <Name>/model.c of each
model), package data of tirefriction so that `tirefriction build` works without a checkout; the
pythonfmu scripts are generated at build time (tirefriction.build).  Nothing here is imported at
run time."""
