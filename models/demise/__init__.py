"""Object-oriented destructive re-entry (MODELS.md section 3).

Importing the package loads nothing; import the submodule you need. Layers, from the bottom:

* compiled kernels over plain floats/arrays: :mod:`.geometry` (reference length, wetted area),
  :mod:`.gravity` (J2-J4), :mod:`.aerodynamics` (drag, Knudsen bridging), :mod:`.heating`
  (free-molecular and DKR fluxes, shape factors, Klett ratios), :mod:`.thermal` (lumped heating
  and melting), :mod:`.dynamics` (equations of motion, right-hand side, event functions),
  :mod:`.integrator` (Dormand-Prince 5(4) with located events);
* plain descriptions, no kernels: :mod:`.objects` (Component, Panel, Spacecraft, InitialState,
  Options, wall_panels) over the shapes of :mod:`models.shapes`, and :mod:`.coefficients`
  (``models/data/demise_coefficients.json`` as the kernels' ``coef`` array, MODELS.md 8);
* :mod:`.packing`: those objects as the kernels' environment, tolerance and parameter vectors;
* the event sequence (MODELS.md 3.3): :mod:`.simulation` (parent phase, panel detachment,
  break-up, fragments; ``simulate``) and :mod:`.casualty` (LMF, casualty area, MODELS.md 3.10);
* :mod:`.tanks`: the tank designs of MODELS.md 6.1-6.3 flown with the parent phase computed
  once per scenario (``cached_parent_phase``, ``tank_design_demise``), so one design costs
  one tank trajectory.
"""
