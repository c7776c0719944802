"""A parametric study, one optimisation per cell: schema (cells and checks), jobs (cells as jobs),
summary (per-cell measures), plots, artifacts (the plots drawn by a worker and stored, through
the cells' completion hook), reconcile (the studies' part of the reconciler's beat), local
(`demisurv study --local`)."""
