"""Frames as pandas DataFrames, with the columns of `flocke session export`'s CSV."""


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

