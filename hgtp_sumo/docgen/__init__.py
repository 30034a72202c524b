"""Generated documentation: ``docs/scenarios.md`` from the config models, ``docs/benchmarks.md``
from benchmark figures (``bench --json``). Each page says what regenerates it; tests fail when a
committed page differs from what its generator writes."""
