"""The tile-packing engine of Hu et al. 2016, over any :class:`~mosaic2d.domain.Domain`.

The pipeline, one module per step:

- :mod:`.placement`, :mod:`.sampling`: tile configurations and the blue-noise initial placement (section 5.1);
- :mod:`.partition`: the approximate chordal axis partition of a chart (section 5.2);
- :mod:`.containment` with :mod:`.lp_active` and :mod:`.lp`: extremal polygon containment (section 5.4);
- :mod:`.pipeline`: Algorithm 2 (synchronised growth under scaling barriers) and Algorithm 1;
- :mod:`.combinatorics`, :mod:`.matching`, :mod:`.diversity`: tile permutation, replacement and hole
  filling (section 6), shape matching (section 6.3) and the shape-frequency objective.
"""

from .pipeline import STAGES, Engine, EngineParams, pack, parse_stages

__all__ = ["STAGES", "Engine", "EngineParams", "pack", "parse_stages"]
