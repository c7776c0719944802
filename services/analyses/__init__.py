"""The analyses wing: one model run per job, at the JSON edge.

mission (the mission-sizing budget and sweep: schemas and runner, no kernel), reentry_schema
and survivability_schema (request schemas and the checks a schema cannot express; the gateway
imports these and no kernel), reentry and survivability (the runners, which call the models),
reentry_plot and survivability_plot, runner (runs a job and records its outcome).
"""
