"""The command line fails cleanly (issue 9 item 4): user errors exit 2 with one line, before
anything is computed; failures exit 1; Ctrl-C exits 130 and leaves no files; files are written
atomically, never through a symlink, never over an existing file without --force."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from cbfkit import cli
from cbfkit.errors import SolverError

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = {**os.environ, "PYTHONPATH": ROOT + os.pathsep + os.environ.get("PYTHONPATH", "")}


def _one_line_error(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("cbfkit: "), err
    return lines[0]


@pytest.fixture
def no_compute(monkeypatch):
    def boom(*a, **k):
        raise AssertionError("computation started before the arguments were checked")
    monkeypatch.setattr(cli, "run_isolated", boom, raising=False)


def _bad_folders(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    yield str(f), "not a folder"
    yield str(f / "sub"), "cannot write"
    yield "", "must name a folder"
    yield "/proc/none/x", "cannot write"
    if os.geteuid() != 0:                      # root can write into a read-only folder
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        yield str(ro), "cannot write"


def test_bad_output_folder_is_a_user_error_before_computing(tmp_path, capsys, no_compute):
    for path, msg in _bad_folders(tmp_path):
        rc = cli.main(["reproduce", "basics", "--save-trajectories", path])
        err = capsys.readouterr().err
        assert rc == 2, path
        assert msg in _one_line_error(err), (path, err)
    assert sorted(os.listdir(tmp_path)) == ["afile"] + (["ro"] if os.geteuid() != 0 else [])


@pytest.mark.parametrize("name", ["robustness", "kkt"])
def test_flag_rejected_where_nothing_is_written(name, tmp_path, capsys, no_compute):
    rc = cli.main(["reproduce", name, "--save-trajectories", str(tmp_path / "d")])
    assert rc == 2
    assert "writes no trajectories" in _one_line_error(capsys.readouterr().err)
    assert not (tmp_path / "d").exists()


def test_existing_files_symlinks_and_force(tmp_path, capsys):
    d = tmp_path / "out"
    d.mkdir()
    (d / "basics_alpha1.0.csv").write_text("SENTINEL\n")
    victim = tmp_path / "victim.txt"
    victim.write_text("VICTIM\n")
    os.symlink("../victim.txt", d / "basics_alpha4.0.csv")
    # an existing file: refused, nothing written at all
    assert cli.main(["reproduce", "basics", "--save-trajectories", str(d)]) == 2
    assert "exists; pass --force" in _one_line_error(capsys.readouterr().err)
    assert sorted(os.listdir(d)) == ["basics_alpha1.0.csv", "basics_alpha4.0.csv"]
    # a symlink is refused even with --force, and its target is untouched
    assert cli.main(["reproduce", "basics", "--save-trajectories", str(d), "--force"]) == 2
    assert "symbolic link" in _one_line_error(capsys.readouterr().err)
    assert victim.read_text() == "VICTIM\n"
    assert (d / "basics_alpha1.0.csv").read_text() == "SENTINEL\n"
    # without the link, --force replaces the file atomically and leaves no temporary file
    os.unlink(d / "basics_alpha4.0.csv")
    assert cli.main(["reproduce", "basics", "--json", "--save-trajectories", str(d), "--force"]) == 0
    out = capsys.readouterr().out.splitlines()
    files = sorted(os.listdir(d))
    assert files == sorted(f"basics_alpha{r['alpha']}.csv" for r in map(json.loads, out))
    assert (d / "basics_alpha1.0.csv").read_text().startswith("t,x,y\n")
    assert victim.read_text() == "VICTIM\n"


def test_failure_during_the_run_is_one_line_exit_1(tmp_path, capsys, monkeypatch):
    def failing(save_trajectories=None):
        raise SolverError("controller failed at t = 1.000 s (step 20) with status 'solver_error'\nat state [0, 0]")
    from cbfkit.papers import registry
    monkeypatch.setattr(registry, "get", lambda name: failing)     # inherited by the forked child
    d = tmp_path / "new" / "deeper"
    rc = cli.main(["reproduce", "basics", "--save-trajectories", str(d)])
    assert rc == 1
    assert "SolverError: controller failed at t = 1.000 s" in _one_line_error(capsys.readouterr().err)
    assert not (tmp_path / "new").exists()                 # the folders it created are removed again


def test_stdout_full_is_one_line_and_nonzero():
    with open("/dev/full", "w") as full:
        p = subprocess.run([sys.executable, "-m", "cbfkit", "list"], stdout=full, stderr=subprocess.PIPE,
                           text=True, env=ENV, timeout=60)
    assert p.returncode == 1
    assert "cannot write the output" in _one_line_error(p.stderr)


def test_first_ctrl_c_stops_lian_with_130_and_no_files(tmp_path):
    out = tmp_path / "traj"
    p = subprocess.Popen([sys.executable, "-m", "cbfkit", "reproduce", "lian", "--json",
                          "--save-trajectories", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=ENV, start_new_session=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        time.sleep(6.0)                        # imports done, IPOPT solving (lian takes minutes)
        assert p.poll() is None
        os.killpg(p.pid, signal.SIGINT)        # like Ctrl-C: the whole process group
        so, se = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.communicate()
    assert p.returncode == 130, se
    assert _one_line_error(se) == "cbfkit: interrupted"
    assert so == ""
    assert not out.exists()


def test_certify_json_keys_and_bad_arguments(capsys):
    rc = cli.main(["certify", "single-integrator", "--scenarios", "3", "--seed", "5", "--jobs", "1", "--json"])
    assert rc == 0
    r = json.loads(capsys.readouterr().out)
    assert set(r) == {"controller", "scenarios", "violations", "raised", "nan",
                      "solver_failures", "worst_h", "failing_seeds", "bound"}
    assert r["scenarios"] == 3 and r["controller"] == "single-integrator"
    assert {"beta", "epsilon"} <= set(r["bound"])
    for bad in (["--scenarios", "0", "--seed", "0"], ["--scenarios", "3", "--seed", "-1"],
                ["--scenarios", "3", "--seed", "0", "--scheduler", "localhost:8786"]):
        with pytest.raises(SystemExit) as e:
            cli.main(["certify", "unicycle", *bad])
        assert e.value.code == 2
