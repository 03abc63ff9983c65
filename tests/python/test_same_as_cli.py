# The same numbers as the CLI: the built `densa` run by subprocess, its CSV parsed here (not by
# the module), every value compared with the Python result printed the way the CSV prints it
# (10 significant digits, fmt's {:.10g}: Python's format(x, '.10g') rounds the same way).
import subprocess

import numpy as np

import densa


def read_csv(path):
    """Metadata dict, column names, rows of text: a plain reader of the curve format."""
    meta, header, rows = {}, None, []
    for line in open(path):
        line = line.rstrip("\n")
        if line.startswith("#"):
            if header is None and ": " in line:
                k, v = line[2:].split(": ", 1)
                meta.setdefault(k, v)
            continue
        if not line:
            continue
        if header is None:
            header = line.split(",")
        else:
            rows.append(line.split(","))
    return meta, header, rows


def assert_same_as_csv(curve, path):
    meta, header, rows = read_csv(path)
    assert curve.names == header
    assert len(curve) == len(rows) > 3
    for j, name in enumerate(header):
        printed = [format(float(x), ".10g") for x in curve[name]]
        assert printed == [r[j] for r in rows], name
    return meta


def run(densa_bin, *args):
    subprocess.run([densa_bin, *args], check=True, capture_output=True, text=True)


def test_unitcell_same_as_cli(densa_bin, tmp_path):
    out = tmp_path / "uc.csv"
    run(densa_bin, "unitcell", "--material", "lead", "--law", "harthong", "--lattice", "bcc",
        "--path", "die", "--rho-max", "0.93", "--points", "60", "--out", str(out))
    c = densa.unitcell(material="lead", law="harthong", lattice="bcc", path="die", rho_max=0.93, points=60)
    meta = assert_same_as_csv(c, out)
    for key in ("law", "coefficients", "material", "sigma0_MPa", "lattice", "path", "rho_start"):
        assert c.find_meta(key) == meta[key], key
    assert meta["tool"] == "densa unitcell" and c.find_meta("tool") == "densa.unitcell (Python)"


def test_compact_same_as_cli(densa_bin, tmp_path):
    pack = tmp_path / "p.txt"
    run(densa_bin, "pack", "--count", "12", "--radius-mm", "0.15", "--box-mm", "0.8,0.8,0.9",
        "--seed", "5", "--out", str(pack))
    # densa.pack gives the CLI's packing (the file has 17 digits: exact).
    p = densa.pack(count=12, radius_mm=0.15, box_mm=(0.8, 0.8, 0.9), seed=5)
    xyzr = np.loadtxt(pack, comments="#")
    np.testing.assert_array_equal(xyzr[:, :3], p["centres"])
    np.testing.assert_array_equal(xyzr[:, 3], p["radii"])
    out = tmp_path / "dem.csv"
    run(densa_bin, "compact", "--packing", str(pack), "--material", "lead", "--law", "harthong",
        "--path", "die", "--rho-max", "0.62", "--strain-per-step", "2e-5", "--friction", "0.2",
        "--out", str(out))
    c = densa.compact(str(pack), material="lead", law="harthong", path="die", rho_max=0.62,
                      strain_per_step=2e-5, friction=0.2)
    meta = assert_same_as_csv(c, out)
    for key in ("options", "result", "steps", "packing", "coefficients"):
        assert c.find_meta(key) == meta[key], key


def cli_options(densa_bin, command):
    """{option: default or None} from `densa COMMAND --help` (CLI11: '--name TYPE=default')."""
    import re
    help_text = subprocess.run([densa_bin, command, "--help"], check=True, capture_output=True, text=True).stdout
    options = {}
    for line in help_text.splitlines():
        m = re.match(r"^\s+(?:-\w,)?--([\w-]+)(?: ([A-Z]+)(?:=(\S+))?)?", line)
        if m:
            options[m.group(1)] = (m.group(2), m.group(3))
    return options


def python_keywords(function):
    """{keyword: default text} from the docstring's 'Keywords and defaults:' line."""
    line = function.__doc__.split("Keywords and defaults: ", 1)[1].splitlines()[0]
    return dict(item.split("=", 1) for item in line.split(", "))


# Options that are files of the CLI run (the Python functions return the results instead),
# and the two renamed ones: --fit is `mode`, --global is `global_` (a Python keyword).
NOT_KEYWORDS = {"help", "out", "plot", "vtk", "report", "data", "packing"}
RENAMED = {"fit": "mode", "global": "global_"}


def test_keywords_are_the_cli_options_with_their_defaults(densa_bin):
    for command, function in (("unitcell", densa.unitcell), ("pack", densa.pack),
                              ("compact", densa.compact), ("fit", densa.fit)):
        kw = python_keywords(function)
        for option, (kind, default) in cli_options(densa_bin, command).items():
            if option in NOT_KEYWORDS:
                continue
            name = RENAMED.get(option, option.replace("-", "_"))
            assert name in kw, f"densa {command} --{option} has no keyword {name} in densa.{command}"
            value = kw.pop(name)
            if kind is None:  # a flag
                assert value == "False", (command, option, value)
            elif default is None:  # no default: the module's own (None, or a file's)
                assert value in ("None",) or kind == "TEXT", (command, option, value)
            elif kind in ("FLOAT", "INT", "UINT"):
                assert float(value) == float(default), (command, option, value, default)
            else:
                assert value.strip("'") == default, (command, option, value, default)
        assert set(kw) <= {"callback"}, f"densa.{command} keywords that are no CLI option: {kw}"


def test_fit_same_as_cli(densa_bin, tmp_path):
    import json
    import pathlib
    fe = pathlib.Path(__file__).resolve().parents[2] / "datasets" / "fe"
    data = [str(fe / "lead_sc_isostatic.csv"), str(fe / "lead_sc_die.csv")]
    out = tmp_path / "lead.json"
    run(densa_bin, "fit", "--data", *data, "--fix", "b2", "--out", str(out))
    cli = json.load(open(out))
    r = densa.fit(data, fix=["b2"])
    # JSON numbers round-trip doubles: the same coefficients, errors and intervals exactly.
    for key in ("coefficients", "parameters", "error_fitted", "error_published", "notes", "residual_sigma"):
        assert r[key] == cli[key], key
    assert r["parameters"]["b2"]["fixed"]
