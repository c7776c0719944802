"""A re-entry analysis: schema (the request and its checks, no kernel), run (the demise model on a
checked request), plot (the trajectory figure)."""
