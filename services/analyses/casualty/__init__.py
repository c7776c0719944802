"""A casualty assessment: risk (E_c and the verdicts of a re-entry result), report (the compliance
report as one HTML page)."""
