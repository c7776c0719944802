"""Survivability analyses: every route is the job router's (services.job_kinds declares the
kind)."""

from __future__ import annotations

from api.job_routes import job_router

router = job_router("/v1/survivability-analyses")
