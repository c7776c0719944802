"""A parametric study, one optimisation per cell: schema (cells and checks), jobs (cells as jobs),
summary (per-cell measures), plots, local (`demisurv study --local`)."""
