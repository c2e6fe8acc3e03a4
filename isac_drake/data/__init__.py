"""Recorded trials and the files users exchange: the Trial, the trial file
format (HDF5), datasets and their manifest, atomic writes, grasp metrics.
numpy and h5py only (no pydrake): a dataset loads on a machine without Drake."""
