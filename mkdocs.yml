# The documentation site: `make docs` (mkdocs build --strict into site/), `make docs-serve`.
site_name: demisurv
site_description: Spacecraft design-for-demise and design-for-survivability service
docs_dir: docs
site_dir: site
strict: true
# Strict link checking: a link to a missing page or anchor, an absolute link or a page left
# out of the nav is a warning, which --strict turns into a failure.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
extra_css:
  - stylesheets/extra.css
markdown_extensions:
  - admonition
  - def_list
  - tables
  - attr_list
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorial: tutorial.md
  - How-to:
      - Using the service: howto/api.md
      - Spacecraft documents: howto/spacecraft.md
      - Your own debris environment (flux tables): survivability-environment.md
      - Ground casualty risk: howto/casualty.md
      - Optimising the tanks: howto/optimisation.md
      - Optimising a whole spacecraft: howto/spacecraft-optimisation.md
      - Monte-Carlo campaigns: howto/campaign.md
      - Robust design: howto/robust-design.md
      - Parametric studies: howto/study.md
      - Exploring a front in the browser: howto/explorer.md
      - Deploying the stack: howto/deploy.md
      - Deploying on Kubernetes: howto/kubernetes.md
      - Sizing a deployment: howto/sizing.md
      - API keys and quotas: howto/keys-and-quotas.md
      - Adding a job kind: howto/job-kinds.md
  - Models:
      - Overview: models/index.md
      - Demise: models/demise.md
      - Survivability: models/survivability.md
      - Mission sizing: models/mission.md
      - The tank design problem: models/tank-problem.md
      - What a result says about itself: models/results.md
      - Validation report: validation.md
  - Reference:
      - Request fields: reference/fields.md
      - Endpoints and input rules: reference/endpoints.md
      - Performance: reference/performance.md
      - Layout of the code: reference/layout.md
  - Glossary: glossary.md
