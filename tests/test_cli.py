"""The ``gramian`` command line."""

import numpy as np
import pytest

import gramian
from gramian.cli import main
from gramian.io import load_model, save_model


def test_demo_reduces_and_plots(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert text.count("(holds;") == 2 and "VIOLATED" not in text
    assert (tmp_path / "bode.png").stat().st_size > 1000
    assert (tmp_path / "hsv.png").stat().st_size > 1000


def test_reduce_example_writes_the_model(tmp_path, capsys):
    out = tmp_path / "r.npz"
    assert main(["reduce", "example:enns", "--order", "1", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "order 1" in text and "6.5741e-02" in text
    red = load_model(out)
    assert red.n == 1 and red.A[0, 0] == pytest.approx(-1.4453, abs=1e-4)


def test_reduce_file_with_tol_and_plot(tmp_path, capsys):
    model = tmp_path / "m.mat"
    save_model(model, gramian.examples.mass_spring_damper(10))
    plot = tmp_path / "bode.png"
    assert main(["reduce", str(model), "--tol", "1e-2", "--method", "spa", "--plot", str(plot)]) == 0
    assert plot.stat().st_size > 1000
    assert "singular_perturbation" in capsys.readouterr().out


def test_reduce_with_hankel_norm_approximation(capsys):
    """Enns' example: the Hankel-norm error is all-pass, ‖G − G_r‖∞ = σ₂ = bound."""
    assert main(["reduce", "example:enns", "--order", "1", "--method", "hna"]) == 0
    text = capsys.readouterr().out
    assert "hankel_norm_approximation" in text
    assert "a-priori error bound: 3.2871e-02" in text and "‖G − G_r‖∞ = 3.2871e-02" in text


def test_reduce_with_schur_bt_matches_balanced_truncation(capsys):
    assert main(["reduce", "example:enns", "--order", "1", "--method", "schur"]) == 0
    text = capsys.readouterr().out
    assert "schur_bt" in text and "a-priori error bound: 6.5741e-02" in text


def test_reduce_reports_bad_input(tmp_path, capsys):
    assert main(["reduce", "example:nope", "--order", "1"]) == 2
    assert "unknown example" in capsys.readouterr().err
    bad = tmp_path / "bad.npz"
    np.savez(bad, A=np.eye(2))
    assert main(["reduce", str(bad), "--order", "1"]) == 2
    assert "no matrix B, C" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["reduce", "example:enns"])  # neither --order nor --tol


@pytest.mark.parametrize("method, name", [("shifted", "shifted_bt"), ("lqg", "lqg_bt")])
def test_reduce_marginally_stable_arm(method, name, capsys):
    assert main(["reduce", "example:arm", "--order", "2", "--method", method]) == 0
    text = capsys.readouterr().out
    assert name in text and "order 2" in text
    # the arm's double pole at 0 stays in the error realization: reported on a grid
    assert "frequencies" in text


def test_reduce_unstable_model(tmp_path, capsys):
    rng = np.random.default_rng(3)
    a = rng.standard_normal((12, 12)) / np.sqrt(12)
    model = tmp_path / "u.npz"
    save_model(model, gramian.StateSpace(a, rng.standard_normal((12, 2)), rng.standard_normal((2, 12))))
    n_unstable = int(np.sum(np.linalg.eigvals(a).real > 0))
    assert main(["reduce", str(model), "--order", str(n_unstable + 2), "--method", "unstable"]) == 0
    assert "unstable_bt" in capsys.readouterr().out
    assert main(["reduce", str(model), "--order", "0", "--method", "unstable"]) == 2
    assert "unstable" in capsys.readouterr().err
