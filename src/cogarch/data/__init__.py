"""A robot's own records as a dataset directory, and learning from / predicting on one.

:func:`read_dataset` / :func:`write_dataset` handle the format (examples/tabletop_dataset/
README.md), :func:`learn` turns a dataset and an agent configuration into a run directory, and
:func:`predict` applies a learnt run to new rows; :mod:`cogarch.data.planted` draws datasets of
any shape whose categories are known (planted), to test and measure learning.
"""

from cogarch.data.dataset import Dataset, modality_files, read_dataset, write_dataset

__all__ = ["Dataset", "modality_files", "read_dataset", "write_dataset"]
