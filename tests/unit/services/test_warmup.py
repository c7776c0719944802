"""A worker loads the model kernels and the figure modules when Celery starts it, not in its
first task; the setting turns it off."""

import json
import os
import subprocess
import sys

PROBE = """
import json, sys
import workers.celery_app
from celery.signals import worker_init
worker_init.send(sender=None)
from models.demise.integrator import integrate
from models.survivability.core.penetration import layout_geometry, penetration_terms
print(json.dumps({"integrate": len(integrate.signatures),
                  "layout_geometry": len(layout_geometry.signatures),
                  "penetration_terms": len(penetration_terms.signatures),
                  "figures": all(m in sys.modules for m in ("matplotlib.backends.backend_agg",
                                                          "matplotlib.backends.backend_svg"))}))
"""


def _probe(warm_up: str) -> dict:
    env = os.environ | {"DEMISURV_WORKER_WARM_UP": warm_up, "DEMISURV_DATABASE_URL": ""}
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True,
                         check=True, timeout=300)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_worker_init_loads_every_kernel_entry_point_and_the_figure_modules():
    assert _probe("true") == {"integrate": 1, "layout_geometry": 1, "penetration_terms": 1,
                              "figures": True}


def test_warm_up_off_leaves_them_to_the_first_task():
    assert _probe("false") == {"integrate": 0, "layout_geometry": 0, "penetration_terms": 0,
                               "figures": False}
