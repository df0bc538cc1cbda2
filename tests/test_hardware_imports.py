"""The hardware runner deploys with numpy, a YAML reader and ur_rtde alone.

The check runs with mujoco, torch, stable-baselines3 and gymnasium made unimportable: the runner's whole import
path must still work, and none of them may be loaded. (tests/test_layers.py checks the same with all of them
installed, and the import graph against the layers.)
"""

import subprocess
import sys

CODE = """
import sys

BLOCKED = ("mujoco", "torch", "stable_baselines3", "gymnasium")
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ImportError(f"blocked: {name}")
        return None
sys.meta_path.insert(0, Block())

import admitgym.hardware
import admitgym.hardware.runner, admitgym.hardware.robot, admitgym.hardware.identify, admitgym.hardware.log
import admitgym.hardware.emulator, admitgym.hardware.emulator.process
import admitgym.profile
from admitgym.cli import build_parser
args = build_parser().parse_args(["run", "--profile", "configs/profiles/paper-table1.yaml", "--robot", "127.0.0.1"])
import rtde_control, rtde_receive
prof = admitgym.profile.load("configs/profiles/paper-table1.yaml")
bad = [m for m in (*BLOCKED, "admitgym.sim", "scipy") if m in sys.modules]
print("LOADED:" + ",".join(bad))
"""


def test_runner_import_path_needs_no_mujoco_torch_sb3_gymnasium():
    out = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "LOADED:", f"the runner's import path loaded {out.stdout.strip()}"


def test_hardware_sources_import_the_twin_only_in_twin_physics():
    from pathlib import Path

    import admitgym.hardware as hw

    root = Path(hw.__file__).parent
    for path in root.rglob("*.py"):
        text = path.read_text()
        for mod in ("mujoco", "torch", "stable_baselines3", "gymnasium"):
            assert f"import {mod}" not in text and f"from {mod}" not in text, f"{path.name} imports {mod}"
        if path.name != "twin_physics.py":
            assert "admitgym.sim" not in text, f"{path.name} imports the twin"
