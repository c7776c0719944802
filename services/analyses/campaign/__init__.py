"""A Monte-Carlo re-entry campaign: schema (the request, no model), sampling (inputs of each
sample), run (the samples and their summary), statistics, records and progress (what the gateway
reads back), jobs (waves of chunked tasks), plots."""
