"""Session recordings: the record types, the HDF5 recorder, the recording sink and the one reader."""
