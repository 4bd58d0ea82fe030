"""Importing the SB3 adapter without SB3 names the extra that brings it."""

import subprocess
import sys


def test_import_without_sb3_names_the_train_extra():
    code = (
        "import sys; sys.modules['stable_baselines3'] = None\n"  # as if it were not installed
        "try:\n"
        "    import macpherson_gym.vector.sb3\n"
        "except ImportError as exc:\n"
        "    print(exc)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "macpherson-gym[train]" in out.stdout
