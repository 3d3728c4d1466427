"""Input/output: HDF5 snapshots in the GADGET-2/GADGET-4 layout (see ``snapshot``)."""
