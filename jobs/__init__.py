"""Jobs: one job = one directory (frozen spec, state, lock, rotated checkpoints, series.h5,
log) and the resumable run loop. Uses the engine; never imports dembatch."""
