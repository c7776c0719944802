"""The optimisation wing: the tank design problem, its optimiser and its distributed evaluation.

Imported by the gateway (no kernel, no DEAP): scenario (schema, cache key), scenario_checks
(the checks a schema cannot express), design (designs, genes, the design space), results
(front, CSV, history), job_input (job kinds and input document), quality (Pareto filter,
hypervolume).

Run by the workers: problem (sizing, the two halves, constraints, fitness), optimiser (the
NSGA-II step, DEAP), algorithm (the search interface: NSGA-II or the design-space sweep),
job_problem (a job's problem, once per process), orchestrator (the step of the generation
state machine), evaluation (the evaluation tasks, units of the platform's barrier),
design_cache, plots; local (the same search in a process pool); study/ (a parametric study, one
optimisation per cell, plugged in through a completion hook).
"""
