"""A spacecraft optimisation input run by the service's engine (:mod:`..orchestrator`,
:mod:`..evaluation`): the same generation records, queues, chunks, leases, cancel and design
cache as the tank problem, through the problem interface of :mod:`..job_problem`.

The halves and their design-cache columns (real meanings):

* demise (``demise`` queue): the model-free check and, when the document passes it, the
  casualty assessment; columns ``liquid_mass_fraction``, ``constraint_violation`` (every
  violation: the check's and the casualty constraints'), ``casualty_area_m2`` (the
  spacecraft's total), ``harmful_copies`` (the copies landing with 15 J or more) and
  ``demisability_index`` (the demised share of all the mass the re-entry flies; the last two
  added for this problem by migration 0015: no earlier column means either). E_c is that area
  times the effective population density of the document's orbit inclination and re-entry
  year (what the assessment computes);
* survivability (``survivability`` queue): ``probability_of_no_penetration`` of the critical
  components (None when the check fails: no model runs).

With an uncertainty block (robust design, :mod:`.robust`) the demise half also flies the
design's re-entry through the N samples, its value's ``robust`` the statistics over them, and
fills the robust columns the tank problem's robust scenarios fill (migration 0008):
``demise_probability`` (here every component of interest demises) and
``casualty_expectation_p95`` (the spacecraft's E_c). The samples' shared part is built once per
process and job (:attr:`SpacecraftJobProblem.samples`, a demise worker's only).

The components' mass (the ``total_mass_kg`` objective) is the check's, recomputed from the
design's document where the orchestrator needs it (no model run, about a millisecond).
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from functools import lru_cache

from sqlalchemy.orm import Session

from services.analyses.casualty.risk import deployment_population, effective_density
from services.optimisation.design_cache import cache_key
from services.optimisation.half_scores import non_finite
from services.optimisation.problem import population_identity
from services.optimisation.scenario import PROBLEM_VERSION
from services.optimisation.spacecraft_design import evaluate, search, space
from services.optimisation.spacecraft_design.local import (checked_front, front_rows,
                                                           objective_scores, search_of,
                                                           uncertainty_provenance)
from services.optimisation.spacecraft_design.schema import SpacecraftOptimisation
from services.platform.materials import materials as material_database
from services.platform.orm import Job
from services.platform.settings import Settings
from models.casualty.assessment import casualty_expectation

from services.optimisation.job_input import SPACECRAFT_INPUT as INPUT_FIELD

#: the design-cache columns of the robust statistics (the demise half's scores 4 and 5)
ROBUST_COLUMNS = ("demise_probability", "casualty_expectation_p95")


def problem_key(request: SpacecraftOptimisation, materials, population) -> str:
    """The design cache's scenario key: the request but its optimiser block and its ranking
    grids (neither changes a half; the uncertainty block counts, when given), the properties
    of every material the document or a variable may use, the population and the problem's
    version."""
    # without an uncertainty block the payload is what it was before robust design existed,
    # so the designs cached then are found again
    exclude = {"optimiser", "resolution"} | ({"uncertainty"} if request.uncertainty is None
                                             else set())
    payload = request.model_dump(mode="json", by_alias=True, exclude=exclude)
    doc = request.document
    names = {doc.spacecraft.structure.material}
    names |= {getattr(c, "material", None) for c in doc.spacecraft.components} - {None}
    names |= {x for v in request.variables if v.path.endswith(".material") for x in v.choices}
    payload["materials"] = {n: {k: x for k, x in materials[n].to_dict().items() if k != "source"}
                            for n in sorted(names) if n in materials}
    payload["population"] = population_identity(population)
    payload["problem"] = f"spacecraft/{PROBLEM_VERSION}"
    return hashlib.sha256(space.canonical_json(payload).encode()).hexdigest()


class SpacecraftJobProblem:
    """The problem interface of :class:`..job_problem.JobProblem` for a spacecraft input."""

    def __init__(self, job: Job, session: Session, settings: Settings):
        self.request = SpacecraftOptimisation.model_validate(job.input[INPUT_FIELD])
        self.materials = material_database(session, settings, job.owner)
        self.population = deployment_population(settings)
        self.space = space.design_space(self.request, self.materials)
        self.key = cache_key(problem_key(self.request, self.materials, self.population),
                             job.owner, settings.design_cache_shared)
        self.algorithm = search_of(self.request, self.space)
        doc = self.request.document
        self.effective_density = effective_density(self.population, doc.orbit.inclination_deg,
                                                   doc.reentry.reentry_year)
        self._check = lru_cache(maxsize=4096)(self._check_of_key)
        self._samples = None
        #: the designs this process has seen, by key: a key is a hash, the values come from the
        #: generation records' genes (:meth:`remember`, :meth:`remember_round`)
        self._designs: dict[str, space.Design] = {}

    @property
    def last_generation(self) -> int:
        return self.algorithm.rounds - 1

    @property
    def samples(self):
        """What every design shares of the uncertainty block's samples (robust design), built
        the first time a demise half needs it."""
        if self._samples is None:
            from services.optimisation.spacecraft_design.robust import problem_samples

            self._samples = problem_samples(self.request, self.materials, self.population)
        return self._samples

    def designs(self, genes: Iterable[list[float]]) -> list[space.Design]:
        out = [space.Design(space.values_of(self.space, g)) for g in genes]
        if len(self._designs) > 100_000:  # a long job: keep what the next steps need
            self._designs.clear()
        self._designs.update((d.key(), d) for d in out)
        return out

    def remember(self, genes: Iterable[list[float]]) -> None:
        """Know the designs of these genes by key (the step that scores them)."""
        self.designs(genes)

    def remember_round(self, connection, job_id: str, generation: int) -> None:
        """Know the designs a generation evaluates (its record's genes): a task gets keys."""
        from sqlalchemy import select

        from services.platform.orm import OptimisationGeneration

        table = OptimisationGeneration.__table__
        row = connection.execute(select(table.c.candidates).where(
            table.c.job_id == job_id, table.c.generation == generation)).first()
        if row is not None:
            self.designs(row.candidates)

    def design(self, design_key: str) -> space.Design:
        try:
            return self._designs[design_key]
        except KeyError:
            raise RuntimeError(f"design {design_key} is not one of the generations this "
                               "process has read") from None

    def document(self, design_key: str) -> dict:
        return space.document_of(self.space, self.design(design_key).values)

    def _check_of_key(self, design_key: str) -> dict:
        return evaluate.check_design(self.request, self.document(design_key), self.materials)

    def evaluate_half(self, half: str, design_key: str) -> tuple:
        design, doc = self.design(design_key), self.document(design_key)
        # checked here, not read from self._check: the models' inputs reuse its expansion
        check, expansion = evaluate.checked(self.request, doc, self.materials)
        if half == "demise":
            value = {"feasible": check["ok"], "check": check}
            violations = dict(check["violations"])
            robust = None
            if check["ok"]:
                value["demise"] = evaluate.evaluate_demise(doc, self.materials, self.population,
                                                           expansion)
                if self.request.uncertainty is not None:
                    from services.optimisation.spacecraft_design.robust import design_statistics

                    robust = design_statistics(self.samples, doc, self.materials, expansion)
                violations |= evaluate.casualty_violations(self.request, value["demise"], robust)
            if self.request.uncertainty is not None:
                value["robust"] = robust
            value["violations"] = violations
            d = value.get("demise") or {}
            scored = {"liquid_mass_fraction": d.get("liquid_mass_fraction"),
                      "constraint_violation": float(sum(violations.values())),
                      "casualty_area_m2": d.get("casualty_area_m2"),
                      "harmful_copies": d.get("harmful_copies"),
                      "demisability_index": d.get("demisability_index")}
            scored |= {name: (robust or {}).get(name) for name in ROBUST_COLUMNS}
        else:
            value = {"feasible": check["ok"]}
            if check["ok"]:
                value |= evaluate.evaluate_survivability(doc, self.materials, expansion)
            scored = {"probability_of_no_penetration":
                      value.get("probability_of_no_penetration")}
        bad = non_finite(value)
        if bad:
            raise ValueError(f"the {half} model returned a non-finite {bad} for design "
                             f"{design_key}")
        return design, value, scored

    def casualty_expectation(self, area_m2: float) -> float:
        return casualty_expectation(area_m2, self.effective_density)

    def fitness_of_scores(self, demise_score, survivability_score, key: str | None = None):
        """[objectives..., violation] from the halves' scores (the demise half's [LMF,
        violation, casualty area, demise probability, E_c p95 (robust design), harmful copies,
        demisability index],
        :func:`..design_cache.score_of`, and PNP); the mass objective from the design's check
        (``key``)."""
        lmf, violation, area = demise_score[:3]
        n = len(self.request.objectives)
        if lmf is None or survivability_score is None:
            return [*([None] * n), violation]
        probability, p95, harmful, index = [*demise_score[3:7], None, None, None, None][:4]

        def figure(name: str) -> float:
            value = {"casualty_expectation": lambda: self.casualty_expectation(area),
                     "probability_of_no_penetration": lambda: survivability_score,
                     "liquid_mass_fraction": lambda: lmf,
                     "harmful_copies": lambda: harmful,
                     "demisability_index": lambda: index,
                     "demise_probability": lambda: probability,
                     "casualty_expectation_p95": lambda: p95,
                     "mass_share": lambda: self._check(key)["mass_kg"] / float(
                         self.request.document.spacecraft.mass_kg)}[name]()
            if value is None:
                raise RuntimeError(f"design {key}'s cached demise half has no {name} (a row "
                                   "written before migration 0015?)")
            return value

        return [*evaluate.ranked_scores(self.request, [evaluate.objective_score(o, figure)
                                                       for o in self.request.objectives]),
                violation]

    def hypervolume(self, fitness) -> float:
        return search.hypervolume(fitness)

    def halves_s(self, figures) -> dict[str, float]:
        from services.job_costs import spacecraft_halves_s

        return spacecraft_halves_s(self.request, figures)

    def setup_s(self, figures) -> dict[str, float]:
        return {"demise": 0.0, "survivability": 0.0}

    def row(self, key: str, demise_half: dict, survivability_half: dict) -> dict:
        """A design's row: as :func:`.evaluate.evaluate_design`'s, with its key, variables and
        document."""
        demise = demise_half.get("demise")
        surv = survivability_half if survivability_half.get("feasible") else None
        violation = float(sum(demise_half["violations"].values()))
        d, robust = demise or {}, demise_half.get("robust") or {}
        fit = self.fitness_of_scores(
            [d.get("liquid_mass_fraction"), violation, d.get("casualty_area_m2"),
             *(robust.get(name) for name in ROBUST_COLUMNS),
             d.get("harmful_copies"), d.get("demisability_index")],
            None if surv is None else surv["probability_of_no_penetration"], key)
        design = self.design(key)
        return {"feasible": demise_half["feasible"] and violation == 0.0,
                "objectives": fit[:-1], "constraint_violation": violation,
                "violations": demise_half["violations"], "check": demise_half["check"],
                "demise": demise, "survivability": surv, "design_key": key,
                "document": self.document(key),
                "variables": space.variable_values(self.space, design)} | (
                    {} if self.request.uncertainty is None
                    else {"robust": demise_half.get("robust")})

    def rows(self, designs: dict, cache: dict) -> list[dict]:
        return [self.row(k, *cache[k]) for k in sorted(designs)
                if k in cache and None not in cache[k]]

    def finish(self, rows: list[dict]) -> tuple[list, float, dict, dict, dict]:
        from services.optimisation.spacecraft_design.plots import (case_name, front_figure,
                                                                   front_variables_files)

        front = checked_front(front_rows(rows), self.request, self.materials)
        hypervolume = search.hypervolume([evaluate.fitness(r) for r in rows])
        objectives = list(self.request.objectives)
        provenance = {"problem": f"spacecraft/{PROBLEM_VERSION}", "scenario_key": self.key,
                      "objective_scores": objective_scores(self.request),
                      "algorithm": "NSGA-II" if len(objectives) == 2 else "NSGA-III"
                      } | uncertainty_provenance(self.request)
        extra = {"objectives": objectives, "variables": self.space.counts}
        artifacts = {name: (mime, front_figure(front, rows, objectives, fmt))
                     for name, mime, fmt in (("front.png", "image/png", "png"),
                                             ("front.svg", "image/svg+xml", "svg"))}
        artifacts |= front_variables_files(front, self.space, objectives, case_name(self.request))
        return front, hypervolume, provenance, extra, artifacts
