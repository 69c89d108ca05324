"""Shared pytest configuration: hypothesis profiles.

``ci`` (default) keeps the suite fast; ``thorough`` runs 10x the examples. Select a
profile with hypothesis' pytest option or with an environment variable (the option
wins when both are given)::

    pytest --hypothesis-profile=thorough
    HYPOTHESIS_PROFILE=thorough pytest

The profiles are registered here, at conftest import, which pytest does before
hypothesis' plugin reads ``--hypothesis-profile`` (``tests/test_hypothesis_profiles.py``
checks both ways).
"""

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci", max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "thorough", max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
