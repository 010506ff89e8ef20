"""TirefrictionError: the base of every exception of the package, the one the command line catches
(each failure is one line on stderr)."""


class TirefrictionError(Exception):
    """A failure the package reports with a message naming what is wrong (a file, a variable, a bound)."""
