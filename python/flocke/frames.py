"""Frames as pandas DataFrames, with the columns of `flocke session export`'s CSV."""

import numpy as np


def to_pandas(frames):
    """A DataFrame of frame records (Client.frames()): one column per field, the 12-wide
    arrays as ``name_0`` .. ``name_11``, in the CSV export's order and names."""
    import pandas as pd  # only who asks for a DataFrame needs pandas

    columns = {}
    for name in frames.dtype.names:
        values = frames[name]
        if values.ndim == 1:
            columns[name] = values
        else:
            for k in range(values.shape[1]):
                columns[f"{name}_{k}"] = values[:, k]
    return pd.DataFrame(columns, copy=False)


def frames_equal(a, b):
    """True when two frame arrays hold the same values (NaN equal to NaN)."""
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    return all(np.array_equal(a[n], b[n], equal_nan=a[n].dtype.kind == "f") for n in a.dtype.names)
