"""The typed HDF5 fields of isac_drake's files: writing arrays and strings,
reading them back with a `Problem` naming what is missing (the file readers
wrap it into their own error, with the file's name)."""

from __future__ import annotations

import h5py
import numpy as np

STR = h5py.string_dtype("utf-8")
COMPRESS = dict(compression="gzip", compression_opts=4, shuffle=True)


class Problem(Exception):
    """A problem found while reading, wrapped by the reader into its file's error."""


def array(g: h5py.Group, name: str, data, *, dtype=np.float64) -> None:
    a = np.ascontiguousarray(data, dtype=dtype)
    g.create_dataset(name, data=a, **(COMPRESS if a.size else {}))


def strings(g: h5py.Group, name: str, items) -> None:
    g.create_dataset(name, data=np.array(list(items), dtype=STR), dtype=STR)


def get(g: h5py.Group, name: str):
    if name not in g:
        raise Problem(f"missing field {name!r}")
    return g[name]


def attr(obj, name: str):
    if name not in obj.attrs:
        where = obj.name.strip("/")
        raise Problem(f"missing field {(where + '/' if where else '') + name!r}")
    return obj.attrs[name]


def floats(g: h5py.Group, name: str) -> np.ndarray:
    return np.asarray(get(g, name)[()], dtype=np.float64)


def strs(g: h5py.Group, name: str) -> tuple[str, ...]:
    return tuple(str(x) for x in np.atleast_1d(get(g, name).asstr()[()]))
