"""A survivability analysis: schema (the request and its checks, no kernel), run (the model on a
checked request), plot (the flux figure)."""
