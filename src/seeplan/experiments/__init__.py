"""Experiments: the paper's Table 1 and timing figures, resumable, local or on Dask."""
