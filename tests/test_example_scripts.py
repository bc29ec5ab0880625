"""The thesis example scripts in ``examples/`` reproduce Enns' chapter V numbers.

Each script runs once as a subprocess (``sys.executable``), all of them at the
same time so that the file costs about as long as the slowest script. Their
printed tables (``[key]`` sections, rows ``label  ours  thesis value``) are
parsed and compared with the values printed in the thesis (paper 002, chapter V
and appendix E), with tolerances that reflect the thesis' printed digits.
Where matplotlib is installed, every script also writes its figure with
``--plot FILE.png``; two more runs, with matplotlib made unimportable, check that
printing works without it and that ``--plot`` is then a one-line error.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SCRIPTS = ("four_disk", "c5a_wing", "plant_reduction_thesis", "weighted_error")
HAVE_MPL = importlib.util.find_spec("matplotlib") is not None
TIMEOUT = 120  # s, per script (each takes a few seconds)

# run a script with `import matplotlib` failing (sys.modules entry None → ImportError)
NO_MPL = ("import runpy, sys; sys.modules['matplotlib'] = None; sys.path.insert(0, {folder!r}); "
          "sys.argv = [{script!r}] + {args!r}; runpy.run_path({script!r}, run_name='__main__')")


def _command(name: str, args: list[str], *, block_matplotlib: bool = False) -> list[str]:
    """Return the command line that runs examples/`name`.py with `args`."""
    script = str(EXAMPLES / f"{name}.py")
    if block_matplotlib:
        code = NO_MPL.format(folder=str(EXAMPLES), script=script, args=args)
        return [sys.executable, "-c", code]
    return [sys.executable, script, *args]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Run every script at once; return {run: (returncode, stdout, stderr)} and the folder."""
    folder = tmp_path_factory.mktemp("example_scripts")
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
               MKL_NUM_THREADS="1", RAYON_NUM_THREADS="1")
    commands = {}
    for name in SCRIPTS:
        args = ["--plot", str(folder / f"{name}.png")] if HAVE_MPL else []
        commands[name] = _command(name, args)
    commands["no-mpl"] = _command("c5a_wing", [], block_matplotlib=True)
    commands["no-mpl --plot"] = _command("c5a_wing", ["--plot", "x.png"], block_matplotlib=True)
    procs = {key: subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                   text=True, cwd=folder, env=env)
             for key, cmd in commands.items()}
    results = {}
    try:
        for key, proc in procs.items():
            try:
                out, err = proc.communicate(timeout=TIMEOUT)
            except subprocess.TimeoutExpired:
                pytest.fail(f"examples/{key}: no result within {TIMEOUT} s")
            results[key] = (proc.returncode, out, err)
    finally:
        for proc in procs.values():
            if proc.poll() is None:
                proc.kill()
                proc.communicate()
    return results, folder


def output(runs, name: str) -> str:
    """Stdout of a run that must have succeeded."""
    code, out, err = runs[0][name]
    assert code == 0, f"{name} failed:\n{err}"
    return out


def table(text: str) -> dict[str, dict[str, tuple[str, str | None]]]:
    """Parse ``[key]`` sections into {key: {label: (ours, thesis or None)}}."""
    sections: dict[str, dict[str, tuple[str, str | None]]] = {}
    current = None
    for line in text.splitlines():
        head = re.match(r"^\[([\w-]+)\]", line)
        if head:
            current = sections.setdefault(head.group(1), {})
        elif current is not None and line.startswith("  "):
            parts = re.split(r"\s{2,}", line.strip())
            if len(parts) >= 2:
                thesis = None
                if len(parts) > 2 and parts[2].startswith("thesis "):
                    thesis = parts[2][len("thesis "):]
                current[parts[0]] = (parts[1], thesis)
    return sections


def num(text: str) -> float:
    """Return the first number in `text`."""
    return float(re.search(r"[-+]?\d+(?:\.\d*)?(?:e[-+]?\d+)?", text).group())


def omega_zeta(text: str) -> tuple[float, float]:
    """Return (ω, ζ) from 'ω = 1.248, ζ = 0.5115'."""
    m = re.fullmatch(r"ω = (\S+), ζ = (\S+)", text)
    return float(m.group(1)), float(m.group(2))


def complex_pair(text: str) -> tuple[float, float]:
    """Return (real, imag) from '-0.01476 ± 0.7645j'."""
    m = re.fullmatch(r"(\S+) ± (\S+)j", text)
    return float(m.group(1)), float(m.group(2))


def test_plant_reduction_thesis(runs):
    """Simple and third-order examples (ch. V) against the thesis' printed values."""
    t = table(output(runs, "plant_reduction_thesis"))
    simple = t["simple"]
    # thesis: G_r = 1.78/(s + 1.36) after five iterations, E∞ = 0.024
    assert simple["gain"][1] == "1.78" and abs(num(simple["gain"][0]) - 1.78) < 5e-3
    assert simple["pole"][1] == "-1.36" and abs(num(simple["pole"][0]) + 1.36) < 5e-3
    assert simple["E_inf"][1] == "0.024" and abs(num(simple["E_inf"][0]) - 0.024) < 5e-4
    assert simple["converged"][0] == "yes" and int(simple["iterations"][0]) <= 10
    assert simple["E_inf < 1 (K_r stabilizes G)"][0] == "yes"
    # thesis G_2 = 0.822(s + 1.14)/(s² + 1.34 s + 1.07), E∞ = 0.0085; the printed gain
    # contradicts the printed E∞ (see the script's docstring): ours is ≈ 1.01
    two = t["third-2"]
    assert two["E_inf"][1] == "0.0085" and abs(num(two["E_inf"][0]) - 0.0085) < 2e-4
    assert abs(num(two["zero"][0]) + 1.14) < 5e-3
    coeffs = [float(c) for c in re.findall(r"[-+]?\d+\.\d+", two["denominator"][0])]
    np.testing.assert_allclose(coeffs, [1.34, 1.07], atol=6e-3)
    assert abs(num(two["gain"][0]) - 1.01) < 0.01 and two["gain"][1].startswith("0.822")
    # thesis G_1 = 1.16/(s + 0.819), E∞ = 0.249
    one = t["third-1"]
    assert abs(num(one["pole"][0]) + 0.819) < 1e-3
    assert abs(num(one["gain"][0]) - 1.16) < 5e-3
    assert one["E_inf"][1] == "0.249" and abs(num(one["E_inf"][0]) - 0.249) < 2e-3
    assert one["converged"][0] == two["converged"][0] == "yes"


def test_c5a_wing(runs):
    """C5A (Tables V.10–V.12, Fig. V.12): sign fix, order 4 poles/zeros, order 2 cycle."""
    t = table(output(runs, "c5a_wing"))
    v11 = t["table-v11"]
    # the printed H[0, 1] breaks F + Fᵀ + HᵀH = 0, the corrected one leaves print rounding
    assert num(v11["max residual, as printed"][0]) > 1
    assert num(v11["max residual, H[0, 1] = +0.2971"][0]) < 3e-3
    for label, ref, tol in (("plant pole pair 1", (1.4, 0.6), 0.03),
                            ("plant pole pair 2", (5.5, 0.09), 0.03),
                            ("plant zero pair 1", (8.1, 0.69), 0.02),
                            ("plant zero pair 2", (11.3, 0.44), 0.02)):
        np.testing.assert_allclose(omega_zeta(v11[label][0]), ref, atol=tol)
    four = t["order-4"]
    assert four["converged"][0] == "yes" and int(four["iterations"][0]) <= 20
    # Table V.12: ω = 1.25, ζ = 0.511 and ω = 5.30, ζ = 0.0925; zeros ω = 10.5, ζ = 0.395
    for label, ref, tol in (("pole pair 1", (1.25, 0.511), (0.005, 0.002)),
                            ("pole pair 2", (5.30, 0.0925), (0.01, 0.001)),
                            ("zero pair 1", (10.5, 0.395), (0.1, 0.01))):
        got = omega_zeta(four[label][0])
        assert abs(got[0] - ref[0]) <= tol[0] and abs(got[1] - ref[1]) <= tol[1], (label, got)
        assert omega_zeta(four[label][1]) == pytest.approx(ref)
    assert "pole pair 3" not in four and "zero pair 2" not in four
    assert num(four["E_inf"][0]) < 1
    two = t["order-2"]
    # thesis: a limit cycle of three points; the chosen (smallest-E∞) member has E∞ > 1
    assert two["limit cycle period"] == ("3", "3")
    members = [float(x) for x in two["E_inf of the cycle members"][0].split(",")]
    assert len(members) == 3 and num(two["E_inf (smallest member)"][0]) == min(members)
    assert min(members) > 1 and two["E_inf > 1 (no guarantee)"][0] == "yes"


def test_four_disk(runs):
    """Four-disk (Tables V.1–V.4, E.4, E.5): weighted K_6 stable, BT unstable at every order."""
    text = output(runs, "four_disk")
    t = table(text)
    assert t["full"]["loop with K_9 stable"][0] == "yes"
    rows = re.findall(r"^\s+(\d)\s+(\S+)\s+(stable|unstable)\s+(\S+)\s+(stable|unstable)\s+(\S+)$",
                      text, flags=re.M)
    assert [int(r[0]) for r in rows] == list(range(1, 9))
    for r, e_inf, fw, fw_re, bt, bt_re in rows:
        assert bt == "unstable" and float(bt_re) > 0, r  # BT destabilizes at every order
        assert (fw == "stable") == (float(fw_re) < 0), r
        if float(e_inf) < 1:  # Table IV.1's robustness theorem
            assert fw == "stable", r
    assert rows[5][2] == "stable" and float(rows[5][1]) <= 0.2  # order 6: E∞ ≤ 0.2 (App. E)
    assert t["orders"]["BT destabilizes at every order"][0] == "yes"
    k6, bt = t["k6"], t["bt"]
    assert k6["closed loop stable"][0] == "yes" and num(k6["E_inf"][0]) <= 0.2
    # Table E.4: least damped closed-loop pair −0.014689 ± 0.76457j
    np.testing.assert_allclose(complex_pair(k6["least damped loop pole"][0]), (-0.01469, 0.7646),
                               atol=5e-4)
    # Table E.5: the K_8 loop's unstable pair 0.014037 ± 0.16785j
    np.testing.assert_allclose(complex_pair(bt["K_8 loop: unstable pole"][0]), (0.01404, 0.1679),
                               atol=5e-4)
    # Table V.4: E_2 = 0.956 (weighted, stable loop) and 0.119 (BT, unstable loop); our
    # weighted K_6 is not digit for digit the thesis' (DC gain 0.0218 against 0.0232)
    e2_fw = num(k6["E_2 = ‖K_9 − K_6‖₂/‖K_9‖₂"][0])
    e2_bt = num(bt["K_6: E_2"][0])
    assert e2_fw == pytest.approx(0.956, rel=0.06) and e2_bt == pytest.approx(0.119, rel=0.03)
    assert e2_fw > 5 * e2_bt and bt["K_6: closed loop stable"][0] == "no"
    assert num(k6["DC gain K_6(0)"][0]) == pytest.approx(0.0232, rel=0.07)


def test_weighted_error(runs):
    """Figs. V.3/V.4: FW-BT puts its error where the weight is small, BT's is flatter."""
    t = table(output(runs, "weighted_error"))
    assert t["setup"]["FW-BT reduced model stable"][0] == "yes"
    cmp = t["compare"]
    assert num(cmp["weighted error"][0]) < 0.2
    assert num(cmp["error near the weight's peak"][0]) < 0.2
    assert num(cmp["error above 30 rad/s"][0]) > 1.5
    assert num(cmp["flatness"][0]) > 2
    for name in ("FW-BT", "BT"):
        s = t[name]
        linf = num(s["‖G − G_r‖∞"][0])
        # the Hamiltonian L∞ norm bounds the numpy grid maxima from above, and the grid
        # comes close where the peak lies in the grid's band (ω ≥ 30)
        assert num(s["max σ(G − G_r), 1 … 4 rad/s"][0]) <= linf * (1 + 1e-3)
        high = num(s["max σ(G − G_r), ω ≥ 30 rad/s"][0])
        assert high <= linf * (1 + 1e-3)
        if num(s["‖G − G_r‖∞ at ω (rad/s)"][0]) >= 30:
            assert high >= 0.9 * linf
        assert num(s["‖W (G − G_r) W‖∞"][0]) < linf


@pytest.mark.skipif(not HAVE_MPL, reason="needs matplotlib (extra 'plot')")
@pytest.mark.parametrize("name", SCRIPTS)
def test_plot_file_written(runs, name):
    """``--plot FILE.png`` writes a nonempty PNG and says so."""
    out = output(runs, name)
    png = runs[1] / f"{name}.png"
    assert f"wrote {png}" in out
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_without_matplotlib(runs):
    """Printing works without matplotlib; ``--plot`` is then a one-line error, exit 2."""
    text = output(runs, "no-mpl")
    assert table(text)["order-4"]["pole pair 1"][1] == "ω = 1.25, ζ = 0.511"
    assert "wrote" not in text
    code, out, err = runs[0]["no-mpl --plot"]
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "--plot needs matplotlib" in lines[0]
