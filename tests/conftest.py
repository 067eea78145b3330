"""Test-session settings.

The reference computations in the tests call astropy directly (AltAz, get_body, ...);
like iisim itself they must never download IERS tables, so the test process turns the
download off globally. iisim's own calls do this only inside ``offline_iers()``
(tested in a fresh interpreter by ``test_sky.test_offline_setting_is_scoped_to_iisim_calls``).

The interrupt tests send SIGINT, as Ctrl-C does. A process started in the background by a
script (``cmd &``) inherits SIGINT ignored, and Python then installs no Ctrl-C handler; so
the session installs Python's own. The CLI processes the tests start inherit it as the
default action (a handler does not survive exec) and install theirs.
"""

import signal

from astropy.utils import iers

iers.conf.auto_download = False
iers.conf.iers_degraded_accuracy = "warn"
signal.signal(signal.SIGINT, signal.default_int_handler)


import importlib.util  # noqa: E402
from pathlib import Path  # noqa: E402

import pytest  # noqa: E402


@pytest.fixture
def build_script():
    """Load ``scripts/<name>.py`` (the catalogue build scripts) as a module."""
    def load(name):
        path = Path(__file__).resolve().parents[1] / "scripts" / f"{name}.py"
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module
    return load
