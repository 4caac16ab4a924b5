"""Bad input exits 2 with one line naming the parameter."""
import subprocess
import sys

import pytest

from continuation.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("argv, needle", [
    (["roots", "no-such-model"], "model: unknown model 'no-such-model'"),
    (["roots", "pendulum", "--set", "zeta=1"], "unknown parameter 'zeta'"),
    (["roots", "pendulum", "--set", "y=1"], "y must be in [0, 1); got 1"),
    (["roots", "pendulum", "--set", "y=1.5"], "y must be in [0, 1); got 1.5"),
    (["roots", "rod-micro", "--set", "tau_g=-3h"], "tau_g must be in (0, inf) s; got -10800"),
    (["simulate", "shoot", "--t-end", "-1h"], "t_end must be in (0, 3.1536e+07] s; got -3600"),
    (["roots", "rod-micro", "--set", "tau_g=2..0h"], "tau_g: malformed value"),
    (["roots", "rod-micro", "--set", "tau_g=20 parsecs"], "tau_g: unknown unit 'parsecs'"),
    (["roots", "rod-micro", "--set", "tau_g=20kg"], "tau_g: unknown unit 'kg'"),
    (["roots", "rod-micro", "--set", "tau_g=3cm"], "tau_g: unit 'cm' is a m unit"),
    (["roots", "pendulum", "--set", "tau2=nan"], "tau2 must be a finite number"),
    (["roots", "pendulum", "--set", "beta=inf"], "beta must be a finite number"),
    (["hopf", "pendulum", "--param", "y", "--range", "0.5"], "--range: expected A:B"),
    (["hopf", "pendulum", "--param", "nope", "--range", "0:1"], "--param: 'nope' is not a parameter"),
    (["roots", "--expr", "__import__('os')"], "function '__import__' is not allowed"),
    (["roots", "--expr", "s.real + 1"], "expr: Attribute is not allowed"),
    (["roots", "--expr", "foo(s)"], "function 'foo' is not allowed"),
    (["roots", "--expr", "s + 1", "--box", "1,0,0,1"], "--box: need RE0 < RE1"),
])
def test_bad_input_exits_2_naming_the_parameter(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    assert needle in err


def test_unknown_subcommand_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["frobnicate"])
    assert exc.value.code == 2


def test_console_script_exit_status():
    proc = subprocess.run([sys.executable, "-m", "continuation.cli", "roots", "pendulum", "--set", "y=2"],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert "y must be in [0, 1); got 2" in proc.stderr
