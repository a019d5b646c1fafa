"""The validation studies, run once per session (minutes; only under ``pytest -m validation``).

The imports are inside the fixtures: the study modules load the paper's cases when imported,
and the default run (which deselects these tests) must not pay for that.
"""

from __future__ import annotations

from typing import Any

import pytest


@pytest.fixture(scope="session")
def open_loop() -> Any:
    from aeroscale.validation import open_loop_page

    return open_loop_page.studies()


@pytest.fixture(scope="session")
def open_loop_context(open_loop: Any) -> dict[str, Any]:
    from aeroscale.validation import open_loop_page

    return open_loop_page.page_context(open_loop)


@pytest.fixture(scope="session")
def control() -> Any:
    from aeroscale.validation import control_page

    return control_page.studies()


@pytest.fixture(scope="session")
def control_context(control: Any) -> dict[str, Any]:
    from aeroscale.validation import control_page

    return control_page.page_context(control)
