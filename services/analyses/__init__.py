"""The analyses wing: one model run per job, at the JSON edge.

mission (the mission-sizing budget and sweep), reentry/, survivability/, casualty/ and campaign/
(each a folder: its request schema and checks, which the gateway imports with no kernel; its
runner, which calls the models; its plots), runner (runs a job and records its outcome).
"""
