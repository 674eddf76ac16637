"""mountscreen from Python: the engine of the `screen` program on NumPy arrays.

analyze, generate, read, write, screen, compare, tune, rank and suggest take what the
command line takes (setup and rule files as paths or as their text, datasets as paths,
dicts of NumPy arrays or pandas DataFrames) and return what `--json` / `--format json`
prints, as Python dicts. Problems with the input raise InputError, whose
`diagnostics` carry each problem's code and position. docs/python.md is the reference.
"""

from . import _mountscreen
from ._mountscreen import InputError, RunError, analyze, compare, generate, rank, screen, suggest, tune, write

__version__ = _mountscreen.__version__

__all__ = [
    "InputError", "RunError", "analyze", "compare", "generate", "rank", "read", "screen", "suggest", "tune", "write",
]


def read(path, columns=None, as_pandas=False, *, threads=None):
    """Reads a Parquet file (or directory of part files) or a CSV file.

    Returns a dict of column name -> NumPy array (all columns, or those named in
    `columns`, in that order); with as_pandas=True a pandas.DataFrame of them.
    """
    data = _mountscreen._read(path, None if columns is None else list(columns), threads)
    if not as_pandas:
        return data
    import pandas  # only when asked for: pandas is optional

    return pandas.DataFrame(data, copy=False)
