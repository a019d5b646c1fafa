"""The pluggy markers of aeroscale's hooks (the hooks themselves: :mod:`aeroscale.hookspecs`).

A module of its own, importing pluggy only, so that ``import aeroscale`` (and with it
``aeroscale --help``) does not load the provider contracts and numpy that the hook
specifications name: measured with ``python -X importtime -c "import aeroscale.cli"``, the
specifications' plain import of :mod:`aeroscale.providers` added about 1 s to start-up.
"""

from __future__ import annotations

import pluggy

PROJECT_NAME = "aeroscale"

hookspec = pluggy.HookspecMarker(PROJECT_NAME)
hookimpl = pluggy.HookimplMarker(PROJECT_NAME)
