"""`cosmopc campaign` and `cosmopc sweep`: the grid on a 2-worker LocalCluster gives the records
a serial run gives; a real `dask scheduler` with two `dask worker`s on loopback loses nothing
when a worker dies mid-campaign or the client is killed and resumed; a sweep of small rooms
rows over two backends; config errors located; the results file never overwritten.

The runs are short: a robot crossing an empty 4 m room (about 0.5 s of CPU each).
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import ROOT, run_cosmopc

from cosmop_lang.campaign.commands import campaign_main, sweep_main
from cosmop_lang.campaign.config import parse_int_list
from cosmop_lang.campaign.results import comparable, read_results
from cosmop_lang.errors import UsageError

pytest.importorskip("distributed")

SCENE = """\
[workspace]
x = 0
y = 0
l = 4000
[agent]
l = 400
[robot]
at = [-1200, 0, 0]
"""

TASK = """\
import cosmop
scene world
bound 2
spec last(900 <= x <= 1300 & -200 <= y <= 200)
"""


def write_campaign(folder: Path, seeds: str, humans: str, extra: str = "") -> Path:
    """A campaign of the short crossing in `folder`: scene.toml, task.cltl, grid.toml."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "scene.toml").write_text(SCENE)
    (folder / "task.cltl").write_text(TASK)
    config = folder / "grid.toml"
    config.write_text(f"""\
[campaign]
seeds = "{seeds}"
humans = [{humans}]
max_time = 120

[[scenes]]
name = "crossing"
task = "task.cltl"
scene = "scene.toml"

[[limits]]
name = "default"
{extra}""")
    return config


def records_of(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


# -- the grid, serial and on a LocalCluster -------------------------------------------------------

def test_seed_lists_take_ranges_lists_and_both():
    assert parse_int_list("1-4", "--seeds") == [1, 2, 3, 4]
    assert parse_int_list("1,5,9", "--seeds") == [1, 5, 9]
    assert parse_int_list("1-3,20,2", "--seeds") == [1, 2, 3, 20]
    with pytest.raises(UsageError, match="--seeds takes numbers and ranges"):
        parse_int_list("1-x", "--seeds")
    with pytest.raises(UsageError, match="the range 5-2 is empty"):
        parse_int_list("5-2", "--seeds")


def test_a_local_cluster_gives_the_records_of_a_serial_run(tmp_path, capsys):
    config = write_campaign(tmp_path, "1-2", "0, 2", extra='[[limits]]\nname = "slow"\n'
                                                          'v_max = 300\n')
    serial, cluster = tmp_path / "serial.jsonl", tmp_path / "cluster.jsonl"
    assert campaign_main(config, seeds=None, humans=None, out=serial, resume=False,
                         workers=0, scheduler=None) == 0
    assert campaign_main(config, seeds=None, humans=None, out=cluster, resume=False,
                         workers=2, scheduler=None) == 0
    a, b = records_of(serial), records_of(cluster)
    assert len(a) == len(b) == 8  # 2 people counts x 2 limit sets x 2 seeds
    assert {r["worker"] for r in a} == {"local"}
    assert all(r["worker"].startswith("tcp://127.0.0.1:") for r in b)
    by_key = {r["key"]: r for r in b}
    assert sorted(by_key) == sorted(r["key"] for r in a)
    for r in a:
        assert comparable(r) == comparable(by_key[r["key"]]), r["key"]
    assert all(r["completed"] and r["error"] is None and r["retried"] is False for r in a)
    # the people differ by seed, so do the runs
    assert len({r["digest"] for r in a if r["humans"] == 2}) == 4
    summary = json.loads((tmp_path / "cluster.summary.json").read_text())
    assert summary["exit_code"] == 0 and summary["finished"] == 8
    assert [(c["humans"], c["limits"], c["runs"], c["completed_pct"])
            for c in summary["conditions"]] == [(0, "default", 2, 100.0), (0, "slow", 2, 100.0),
                                                (2, "default", 2, 100.0), (2, "slow", 2, 100.0)]
    assert (tmp_path / "cluster.summary.png").stat().st_size > 0
    assert "| crossing | 2 | mixed | slow | 2 | 100.0% |" in capsys.readouterr().out


@pytest.mark.slow
def test_forty_runs_on_a_local_cluster_match_the_serial_runs(tmp_path, capsys):
    config = write_campaign(tmp_path, "1-10", "0, 1, 2, 3")
    serial, cluster = tmp_path / "serial.jsonl", tmp_path / "cluster.jsonl"
    campaign_main(config, seeds=None, humans=None, out=serial, resume=False, workers=0,
                  scheduler=None)
    campaign_main(config, seeds=None, humans=None, out=cluster, resume=False, workers=2,
                  scheduler=None)
    a, b = records_of(serial), {r["key"]: r for r in records_of(cluster)}
    assert len(a) == len(b) == 40
    for r in a:
        assert comparable(r) == comparable(b[r["key"]]), r["key"]


# -- a cluster started by hand: dask scheduler + dask worker on loopback ----------------------------

def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class HandCluster:
    """`dask scheduler` and `dask worker` processes on 127.0.0.1, as a user starts them."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.address = f"tcp://127.0.0.1:{_free_port()}"
        self.procs: list[subprocess.Popen] = []
        self.env = dict(os.environ, PYTHONPATH=str(ROOT))
        self.scheduler = self._start("scheduler", "--host", "127.0.0.1", "--port",
                                     self.address.rsplit(":", 1)[1], "--no-dashboard")
        self.workers: list[subprocess.Popen] = []

    def _start(self, *args: str) -> subprocess.Popen:
        log = open(self.folder / f"dask-{len(self.procs)}.log", "wb")  # noqa: SIM115
        proc = subprocess.Popen([sys.executable, "-m", "dask", *args], stdout=log,
                                stderr=subprocess.STDOUT, env=self.env, start_new_session=True)
        self.procs.append(proc)
        return proc

    def add_worker(self) -> subprocess.Popen:
        proc = self._start("worker", self.address, "--nthreads", "1", "--no-nanny",
                           "--no-dashboard", "--host", "127.0.0.1")
        self.workers.append(proc)
        return proc

    def wait_for_workers(self, n: int) -> None:
        from distributed import Client

        with Client(self.address, timeout="30s") as client:
            client.wait_for_workers(n, timeout=60)

    def close(self) -> None:
        for proc in self.procs:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()


@pytest.fixture(scope="module")
def hand_cluster(tmp_path_factory):
    cluster = HandCluster(tmp_path_factory.mktemp("dask"))
    try:
        cluster.add_worker()
        cluster.add_worker()
        cluster.wait_for_workers(2)
        yield cluster
    finally:
        cluster.close()


def _start_campaign(config: Path, out: Path, address: str, *more: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("COSMOP_DEBUG", None)
    return subprocess.Popen([sys.executable, "-m", "cosmop_lang.cli", "campaign", str(config),
                             "--out", str(out), "--scheduler", address, *more],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def _wait_for_records(path: Path, n: int, proc: subprocess.Popen, timeout: float = 120) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if path.exists() and len(path.read_text().splitlines()) >= n:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    raise AssertionError(f"fewer than {n} records in {path} after {timeout} s")


def test_a_sweep_of_small_rooms_rows_over_two_backends(hand_cluster, tmp_path, capsys):
    config = tmp_path / "rooms.toml"
    config.write_text('[sweep]\nbackends = ["z3", "yices"]\nbounds = ["task", "auto"]\n'
                      '[[scenes]]\nexample = "rooms"\nrooms = [1, 4]\nsize = 8\n')
    out = tmp_path / "rooms.jsonl"
    assert sweep_main(config, backends=None, out=out, resume=False, workers=None,
                      scheduler=hand_cluster.address) == 0
    got = {(r["scene"], r["bound"], r["backend"]): (r["status"], r["K"])
           for r in records_of(out)}
    # 4 rooms: the task's bound is 6n - 4 = 8; the smallest, 4n - 3 = 5
    assert got == {("rooms1-8m", "task", "z3"): ("sat", 2), ("rooms1-8m", "task", "yices"): ("sat", 2),
                   ("rooms1-8m", "auto", "z3"): ("sat", 0), ("rooms1-8m", "auto", "yices"): ("sat", 0),
                   ("rooms4-8m", "task", "z3"): ("sat", 8), ("rooms4-8m", "task", "yices"): ("sat", 8),
                   ("rooms4-8m", "auto", "z3"): ("sat", 5), ("rooms4-8m", "auto", "yices"): ("sat", 5)}
    summary = json.loads((tmp_path / "rooms.summary.json").read_text())
    assert summary["problems"]["disagreements"] == []
    assert len(summary["conditions"]) == 8
    assert "| rooms4-8m | auto | yices | 1 | sat | 5 |" in capsys.readouterr().out


def test_a_killed_worker_and_a_killed_client_lose_and_duplicate_nothing(hand_cluster, tmp_path):
    from distributed import Client

    config = write_campaign(tmp_path, "1-8", "1")
    out = tmp_path / "kill.jsonl"
    proc = _start_campaign(config, out, hand_cluster.address)
    # kill a worker while it holds a task of the campaign
    victim = None
    with Client(hand_cluster.address, timeout="30s") as watcher:
        end = time.monotonic() + 120
        while victim is None and time.monotonic() < end:
            busy = [w for w, keys in watcher.processing().items()
                    if any(str(k).startswith("task-") for k in keys)]
            if busy:
                victim = busy[0]
            else:
                assert proc.poll() is None, proc.communicate()
                time.sleep(0.02)
        assert victim is not None
        port = int(victim.rsplit(":", 1)[1])
        for w in hand_cluster.workers:
            if w.poll() is None and _listens(w.pid, port):
                os.killpg(w.pid, signal.SIGKILL)
                w.wait()
                break
        else:
            raise AssertionError(f"no worker process listens on {victim}")
    _stdout, stderr = proc.communicate(timeout=180)
    assert proc.returncode == 0, stderr
    records = records_of(out)
    keys = [r["key"] for r in records]
    assert sorted(keys) == sorted(f"crossing/h1/mixed/default/s{s}" for s in range(1, 9))
    retried = [r for r in records if r["retried"]]
    assert retried, "the task of the killed worker ran again and says so"
    assert all(r["worker"] != victim for r in retried)

    # a client killed mid-way, then resumed: one record per task
    hand_cluster.add_worker()
    hand_cluster.wait_for_workers(2)
    config = write_campaign(tmp_path / "again", "1-8", "1")
    out = tmp_path / "resume.jsonl"
    proc = _start_campaign(config, out, hand_cluster.address)
    _wait_for_records(out, 3, proc)
    proc.kill()
    proc.wait()
    before = records_of(out)
    assert 3 <= len(before) < 8
    proc = _start_campaign(config, out, hand_cluster.address, "--resume")
    _stdout, stderr = proc.communicate(timeout=180)
    assert proc.returncode == 0, stderr
    assert f"{len(before)} of 8 tasks already finished" in stderr
    after = records_of(out)
    assert after[: len(before)] == before
    assert sorted(r["key"] for r in after) == sorted(
        f"crossing/h1/mixed/default/s{s}" for s in range(1, 9))


def _listens(pid: int, port: int) -> bool:
    """Whether process `pid` has a TCP socket listening on `port` (Linux /proc)."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    for line in Path("/proc/net/tcp").read_text().splitlines()[1:]:
        fields = line.split()
        local, state, inode = fields[1], fields[3], fields[9]
        if state == "0A" and int(local.split(":")[1], 16) == port and inode in inodes:
            return True
    return False


# -- the results file and errors -----------------------------------------------------------------

def test_an_existing_results_file_without_resume_is_refused(tmp_path):
    config = write_campaign(tmp_path, "1", "0")
    out = tmp_path / "r.jsonl"
    out.write_text("keep me\n")
    r = run_cosmopc("campaign", config, "--out", out, "--workers", "0")
    assert r.exit_code == 2
    assert f"error: {out} exists; pass --resume to continue it" in r.stderr
    assert out.read_text() == "keep me\n"


def test_a_torn_last_line_is_reported_and_its_task_runs_again(tmp_path, capsys):
    config = write_campaign(tmp_path, "1-2", "0")
    out = tmp_path / "r.jsonl"
    assert campaign_main(config, seeds="1", humans=None, out=out, resume=False, workers=0,
                         scheduler=None) == 0
    whole = out.read_text()
    out.write_text(whole + '{"key": "crossing/h0/mixed/default/s2", "kind"')
    assert campaign_main(config, seeds=None, humans=None, out=out, resume=True, workers=0,
                         scheduler=None) == 0
    stderr = capsys.readouterr().err
    assert f"{out}:2: ignored a torn line (not a whole record): that task runs again" in stderr
    assert "1 of 2 tasks already finished" in stderr
    lines = out.read_text().splitlines()
    assert lines[0] == whole.rstrip("\n") and lines[1].endswith('"kind"')
    assert sorted(r["key"] for r in read_results(out).records.values()) == [
        "crossing/h0/mixed/default/s1", "crossing/h0/mixed/default/s2"]


def test_ctrl_c_keeps_the_finished_records_and_exits_3(tmp_path):
    config = write_campaign(tmp_path, "1-40", "0")
    out = tmp_path / "r.jsonl"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    # a Ctrl-C at a terminal: SIGINT to the whole process group, the cluster's workers too
    proc = subprocess.Popen([sys.executable, "-m", "cosmop_lang.cli", "campaign", str(config),
                             "--out", str(out), "--workers", "2"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env, start_new_session=True)
    _wait_for_records(out, 2, proc)
    os.killpg(proc.pid, signal.SIGINT)
    _stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 3, stderr
    assert "campaign: interrupted;" in stderr and "cosmopc: interrupted" in stderr
    assert "Traceback" not in stderr
    kept = records_of(out)
    assert 2 <= len(kept) < 40
    assert all(r["error"] is None for r in kept)
    summary = json.loads((tmp_path / "r.summary.json").read_text())
    assert summary["interrupted"] and summary["finished"] == len(kept)
    assert summary["exit_code"] == 3


def test_a_bad_config_value_is_located(tmp_path):
    config = write_campaign(tmp_path, "1", "0")
    text = config.read_text().replace("humans = [0]", 'humans = ["many"]')
    config.write_text(text)
    r = run_cosmopc("campaign", config, "--workers", "0", cwd=tmp_path)
    assert r.exit_code == 2
    assert r.stderr.startswith(f"{config}:3:10: error: campaign.humans: expected a whole "
                               "number, a list of them, or a range")
    assert '  humans = ["many"]\n           ^' in r.stderr


def test_an_unknown_scene_key_is_located_with_a_suggestion(tmp_path):
    config = write_campaign(tmp_path, "1", "0")
    config.write_text(config.read_text().replace('task = "task.cltl"', 'tsak = "task.cltl"'))
    r = run_cosmopc("campaign", config, "--workers", "0", cwd=tmp_path)
    assert r.exit_code == 2
    assert f"{config}:8:8: error: scenes[0].tsak: unknown key `tsak`" in r.stderr


def test_without_dask_the_command_says_how_to_install_it(tmp_path):
    config = write_campaign(tmp_path, "1", "0")
    code = ("import sys; sys.modules['distributed'] = None; sys.argv = ['cosmopc', 'campaign', "
            f"{str(config)!r}, '--out', {str(tmp_path / 'r.jsonl')!r}]; "
            "from cosmop_lang.cli import main; main()")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    run = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, env=env,
                         timeout=60)
    assert run.returncode == 2
    assert "needs dask.distributed, which is not installed" in run.stderr
    assert 'pip install "cosmop-lang[cluster]"' in run.stderr
    assert not (tmp_path / "r.jsonl").exists()


def test_a_missing_scene_file_is_located_at_its_key(tmp_path):
    from cosmop_lang.campaign.config import ConfigError, read_campaign

    config = write_campaign(tmp_path, "1", "0")
    config.write_text(config.read_text().replace('scene = "scene.toml"', 'scene = "gone.toml"'))
    with pytest.raises(ConfigError) as e:
        read_campaign(config)
    assert str(e.value).startswith(f"{config}:9:9: error: scenes[0].scene: "
                                   f"{tmp_path / 'gone.toml'}: no such file")


def test_a_sweep_needs_known_backends(tmp_path):
    from cosmop_lang.campaign.config import ConfigError, read_sweep

    config = tmp_path / "s.toml"
    config.write_text('[sweep]\nbackends = ["z3", "z4"]\n[[scenes]]\nexample = "rooms"\n')
    with pytest.raises(ConfigError) as e:
        read_sweep(config)
    assert str(e.value).startswith(f"{config}:2:12: error: sweep.backends: unknown backend 'z4'")


@pytest.mark.parametrize(("value", "shown"), [
    ("1" + "0" * 400, "100000000000...(401 digits)"), ("inf", "Infinity"), ("1e999", "1E+999")])
def test_a_number_past_what_a_float_holds_is_a_config_error(tmp_path, value, shown):
    """Found by benchmarks/fuzz_cli: `max_time` of 10^400 was exit 4 (`OverflowError: int too
    large to convert to float`), and `inf` was taken: a run without an end."""
    from cosmop_lang.campaign.config import ConfigError, read_campaign

    config = tmp_path / "c.toml"
    config.write_text(f'[campaign]\nmax_time = {value}\n[[scenes]]\nexample = "cleanup"\n')
    with pytest.raises(ConfigError) as e:
        read_campaign(config)
    assert str(e.value).splitlines()[0] == (
        f"{config}:2:12: error: campaign.max_time: must be a finite number, not {shown}")
    assert e.value.exit_code == 2


def test_more_people_than_a_float_holds_is_a_config_error(tmp_path):
    """Found by benchmarks/fuzz_cli (seed 149947): `humans = [10^400]` ran its task (which
    failed: they do not fit), then the summary's plot was exit 4 (`OverflowError`)."""
    from cosmop_lang.campaign.config import ConfigError, read_campaign

    config = tmp_path / "c.toml"
    config.write_text(f'[campaign]\nhumans = [{"1" + "0" * 400}]\n[[scenes]]\n'
                      'example = "cleanup"\n')
    with pytest.raises(ConfigError) as e:
        read_campaign(config)
    assert str(e.value).splitlines()[0] == (
        f"{config}:2:10: error: campaign.humans: at most 100000, not "
        "100000000000...(401 digits)")
    with pytest.raises(UsageError) as flag:
        campaign_main(write_campaign(tmp_path / "w", "1", "0"), seeds=None, humans="100001",
                      out=tmp_path / "r.jsonl", resume=False, workers=0, scheduler=None)
    assert str(flag.value) == "error: --humans: at most 100000 people, not 100001"


def test_a_task_that_fails_records_its_error_and_the_grid_goes_on(tmp_path, capsys):
    config = write_campaign(tmp_path, "1", "40, 0")  # 40 people do not fit in the 4 m room
    out = tmp_path / "r.jsonl"
    code = campaign_main(config, seeds=None, humans=None, out=out, resume=False, workers=0,
                         scheduler=None)
    failed, ran = records_of(out)
    assert failed["key"] == "crossing/h40/mixed/default/s1"
    assert failed["error"]["type"] == "InputError" and failed["error"]["exit_code"] == 2
    assert "cannot place 40 people" in failed["error"]["message"]
    assert ran["key"] == "crossing/h0/mixed/default/s1" and ran["completed"]
    assert code == 2
    shown = capsys.readouterr()
    assert "**errors** (1): crossing/h40/mixed/default/s1" in shown.out
    # the exit 2 says what was wrong, in the `FILE: error:` form (found by benchmarks/fuzz_cli)
    assert shown.err.splitlines()[-1] == (
        f"{config}: error: crossing/h40/mixed/default/s1: cannot place 40 people in the free "
        f"space of {tmp_path / 'scene.toml'}")
