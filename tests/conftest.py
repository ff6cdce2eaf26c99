"""Shared test configuration: hypothesis profiles.

``HYPOTHESIS_PROFILE=ci`` (set by CI) runs every property of ``test_properties.py`` on
>= 2000 examples; the ``default`` profile is modest and fast for local runs. Both are
derandomized (the same examples every run) and have no deadline (no timed tests).
"""

import os

from hypothesis import HealthCheck, settings

CI_EXAMPLES = 2000
"""Examples per property in the ``ci`` profile."""

_COMMON = dict(
    deadline=None, derandomize=True, print_blob=True, suppress_health_check=(HealthCheck.too_slow,)
)
settings.register_profile("default", max_examples=60, **_COMMON)
settings.register_profile("ci", max_examples=CI_EXAMPLES, **_COMMON)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
