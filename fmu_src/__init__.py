"""The FMU sources: one pythonfmu script per model and native/, the C FMUs.

Installed with the package as tirefriction.fmu_src (see pyproject.toml) so that
`tirefriction build` works without a checkout; nothing here is imported at run time."""
