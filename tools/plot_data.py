"""The time series of a `dexelmill run` for the plot scripts: the columns asked for, read with
numpy's loadtxt (C; several times faster than genfromtxt or the csv module on 1e5 rows)."""
import numpy as np


def read_columns(path, names=None):
    """{name: array} for the header's names (all when names is None)."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    wanted = header if names is None else list(names)
    cols = [header.index(n) for n in wanted]
    data = np.loadtxt(path, delimiter=",", skiprows=1, usecols=cols, ndmin=2)
    return {n: data[:, i] for i, n in enumerate(wanted)}
