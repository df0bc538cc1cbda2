"""Experiment II end to end through the real client: the twin emulator with the pole, cP against cN."""

from __future__ import annotations

import csv
import re
import subprocess
import sys

import pytest

from admitgym.hardware.emulator.process import EmulatorProcess

PROFILE = "configs/profiles/paper-table1.yaml"
CONTACT_ANGLE = -2.6758  # joint 0 at the pole (configs/scenarios/contact.yaml)


def run_experiment(tmp_path, variant, host):
    prof = tmp_path / f"{variant}.yaml"
    prof.write_text(open(PROFILE).read().replace("variant: cP", f"variant: {variant}"))
    pd = tmp_path / "pd.csv"
    pd.write_text("time,pd0\n0,-2.67\n1,-2.67\n5,-2.71\n")  # p_d from t = 1 s at -0.01 rad/s
    log = tmp_path / f"{variant}.csv"
    with EmulatorProcess(host, physics="twin", scenario="contact", duration_s=60, ready_timeout_s=60) as emu:
        out = subprocess.run([sys.executable, "-m", "admitgym", "run", "--profile", str(prof), "--robot", host,
                              "--duration", "4", "--pd", str(pd), "--log", str(log), "--max-overruns", "200",
                              "--watchdog-hz", "5", "--stall-timeout", "0.5", "--excursion", "1.0"],
                             capture_output=True, text=True, timeout=60)  # fmt: skip
    assert out.returncode == 0, out.stderr
    m = re.search(r"cycles (\d+), overruns (\d+)", out.stdout)
    cycles, overruns = int(m.group(1)), int(m.group(2))
    # late cycles add dead time (which is what makes cN bounce): reported with the separations, not a reason
    # to skip, since only the mechanism is asserted
    print(f"{variant}: {cycles} cycles, {overruns} overruns in 4 s")
    with open(log) as fh:
        q = [(float(r["time_s"]), float(r["q0"])) for r in csv.DictReader(fh)]
    first = next(i for i, (_, x) in enumerate(q) if x <= CONTACT_ANGLE)
    after = [x for _, x in q[first:]]
    separation_mrad = (max(after) - CONTACT_ANGLE) * 1e3
    away = sum(x > CONTACT_ANGLE + 2e-4 for x in after) / len(after)
    contacts = len(emu.events("contact_start"))
    return q[first][0], separation_mrad, away, contacts


@pytest.mark.slow
def test_experiment_2_runs_through_the_real_client_for_both_controllers(tmp_path):
    # mechanism, not outcome: both controllers drive the twin emulator's arm onto the pole through ur_rtde at
    # 500 Hz, with no fault; whether cN bounces is a property of the twin's unknowns (admitgym reproduce
    # --ensemble), so the separations are printed, not asserted
    for variant, host in (("cP", "127.0.51.1"), ("cN", "127.0.51.2")):
        t_contact, separation_mrad, away, contacts = run_experiment(tmp_path, variant, host)
        assert 1.3 < t_contact < 2.0  # contact near t = 1.58 s as in the paper
        assert contacts >= 1
        print(
            f"{variant}: contact at {t_contact:.3f} s, largest separation {separation_mrad:.2f} mrad, "
            f"{away:.1%} of samples off the pole, {contacts} contact starts"
        )
