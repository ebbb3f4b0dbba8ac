"""``eant evolve --scheduler ADDRESS``: runs on a real Dask cluster (a scheduler and two
workers, each its own process) give the files of ``--workers 1``, a worker killed in the
middle of a run included; every way of not reaching a usable cluster is one line, exit 2.

Every process a test starts is in a session of its own and dies with the test process
(``procs.die_with_parent``); the fixtures kill their process groups however a test ends.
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

from eantlang.procs import die_with_parent

distributed = pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[2]
# Short timeouts: an unreachable scheduler and one without workers are told in seconds.
ENV = dict(
    os.environ,
    PYTHONPATH=str(ROOT),
    DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT="3s",
)
# A crawler asking for all of v* spends its whole budget here: many generations.
CRAWLER = ["crawler", "--seed", "5", "--target", "1", "--quiet"]
DPOLE = ["dpole", "--seed", "1", "--budget", "2000", "--quiet"]
TIMING = frozenset({"timings.csv", "timings.json"})  # the measurements: wall and CPU times


def _files(d: Path) -> dict[str, bytes]:
    """Every file of a run directory but one of timings, byte for byte."""
    return {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.name not in TIMING}


def _eant(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "eantlang", "evolve", *args]
    return subprocess.run(cmd, env=ENV, capture_output=True, text=True, timeout=timeout)


def _xor_on(address: str, tmp_path: Path) -> subprocess.CompletedProcess:
    """``eant evolve xor --scheduler ADDRESS`` into ``tmp_path/x``, within a minute."""
    return _eant("xor", "--scheduler", address, "--out", str(tmp_path / "x"), timeout=60)


class Cluster:
    """A scheduler and workers, each ``python -m dask ...`` in a session of its own."""

    def __init__(self, where: Path) -> None:
        self.where = where
        self.procs: list[subprocess.Popen] = []
        self.workers: list[subprocess.Popen] = []
        file = where / "scheduler.json"
        self._start(
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--scheduler-file",
            str(file),
            "--no-dashboard",
        )
        deadline = time.monotonic() + 60
        while not file.exists() or not file.read_text().strip().endswith("}"):
            assert time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.1)
        self.address = json.loads(file.read_text())["address"]

    def _start(self, *args: str, env: dict | None = None) -> subprocess.Popen:
        log = open(self.where / f"{args[0]}-{len(self.procs)}.log", "wb")  # noqa: SIM115
        proc = subprocess.Popen(
            [sys.executable, "-m", "dask", *args],
            env=env or ENV,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
            preexec_fn=die_with_parent,
        )
        log.close()
        self.procs.append(proc)
        return proc

    def add_worker(self, env: dict | None = None) -> subprocess.Popen:
        """One worker process of one thread (no nanny: killing it kills the worker)."""
        proc = self._start(
            "worker",
            self.address,
            "--nthreads",
            "1",
            "--nworkers",
            "1",
            "--no-nanny",
            "--no-dashboard",
            "--death-timeout",
            "60",
            env=env,
        )
        self.workers.append(proc)
        return proc

    def wait_for(self, n: int) -> None:
        with distributed.Client(self.address, timeout=30) as client:
            client.wait_for_workers(n, timeout=60)

    def close(self) -> None:
        for proc in self.procs:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = Cluster(tmp_path_factory.mktemp("cluster"))
    try:
        c.add_worker()
        c.add_worker()
        c.wait_for(2)
        yield c
    finally:
        c.close()


def test_runs_on_a_cluster_give_the_files_of_one_worker(cluster, tmp_path):
    crawler = [*CRAWLER, "--budget", "1500"]
    for args, name in ((crawler, "crawler"), (DPOLE, "dpole")):
        here = _eant(*args, "--workers", "1", "--out", str(tmp_path / f"{name}-1"))
        there = _eant(*args, "--scheduler", cluster.address, "--out", str(tmp_path / name))
        assert here.returncode == there.returncode == 0, there.stderr
        assert there.stderr == "" and there.stdout == here.stdout.replace(f"{name}-1", name)
        assert _files(tmp_path / name) == _files(tmp_path / f"{name}-1")
        assert {"summary.json", "history.csv", "checkpoint.json"} <= set(_files(tmp_path / name))
    # An interrupted run continues on the cluster, to the same files.
    from eantlang.evolution import EvolutionConfig, evolve
    from eantlang.tasks.registry import make_task

    class Stop(Exception):
        pass

    def stop(record):
        if record.generation == 2:
            raise Stop

    with pytest.raises(Stop):
        evolve(
            make_task("crawler", target=1.0),
            EvolutionConfig(budget=1500),
            seed=5,
            out=tmp_path / "cut",
            callback=stop,
        )
    done = _eant("--resume", str(tmp_path / "cut"), "--scheduler", cluster.address, "--quiet")
    assert done.returncode == 0, done.stderr
    assert _files(tmp_path / "cut") == _files(tmp_path / "crawler-1")


def _start_run(c: Cluster, out: Path, args: list[str]) -> subprocess.Popen:
    """``eant evolve ARGS --scheduler`` on ``c`` into ``out``, once it has checkpointed its
    third generation (the run goes on)."""
    cmd = [sys.executable, "-m", "eantlang", "evolve", *args, "--scheduler", c.address]
    run = subprocess.Popen(
        [*cmd, "--out", str(out)],
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=die_with_parent,
    )
    c.procs.append(run)
    checkpoint = out / "checkpoint.json"
    deadline = time.monotonic() + 120
    while not checkpoint.exists() or json.loads(checkpoint.read_text())["generation"] < 3:
        assert run.poll() is None and time.monotonic() < deadline, run.communicate()
        time.sleep(0.05)
    return run


def _generation(out: Path) -> int:
    return json.loads((out / "checkpoint.json").read_text())["generation"]


def test_a_worker_killed_in_the_middle_changes_nothing(tmp_path):
    # A lost worker's work is done again by the other: the same files.  A lost scheduler
    # stops the run with one line and its resume hint; the resume gives the same files.
    args = [*CRAWLER, "--budget", "6000"]
    c = Cluster(tmp_path)
    try:
        c.add_worker()
        victim = c.add_worker()
        c.wait_for(2)
        run = _start_run(c, tmp_path / "run", args)
        with distributed.Client(c.address, timeout=30) as client:
            (address,) = (w for w, pid in client.run(os.getpid).items() if pid == victim.pid)
            # Killed while the scheduler has given it work: that work is lost with it.
            deadline = time.monotonic() + 60
            while not client.processing([address])[address]:
                assert run.poll() is None and time.monotonic() < deadline
            victim.send_signal(signal.SIGKILL)
        killed_at = _generation(tmp_path / "run")
        _, err = run.communicate(timeout=300)
        assert run.returncode == 0, err
        assert err == "", err
        final = json.loads((tmp_path / "run" / "checkpoint.json").read_text())
        assert final["finished"] and final["generation"] > killed_at + 2  # ran on after it
        run = _start_run(c, tmp_path / "cut", args)
        os.killpg(c.procs[0].pid, signal.SIGKILL)  # the scheduler
        _, err = run.communicate(timeout=120)
    finally:
        c.close()
    assert run.returncode == 2, err
    assert err.count("\n") == 1 and err.startswith("eant evolve: error: the Dask cluster at "), err
    assert err.endswith(
        f"continue with: eant evolve --resume {tmp_path / 'cut'} --scheduler {c.address}\n"
    ), err
    assert not json.loads((tmp_path / "cut" / "checkpoint.json").read_text())["finished"]
    done = _eant("--resume", str(tmp_path / "cut"), "--quiet")
    assert done.returncode == 0, done.stderr
    here = _eant(*args, "--workers", "1", "--out", str(tmp_path / "one"))
    assert here.returncode == 0, here.stderr
    assert _files(tmp_path / "run") == _files(tmp_path / "one") == _files(tmp_path / "cut")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _one_line(done: subprocess.CompletedProcess, *words: str) -> str:
    assert done.returncode == 2, done.stderr
    assert done.stdout == "" and done.stderr.count("\n") == 1, done.stderr
    assert done.stderr.startswith("eant evolve: error: "), done.stderr
    for word in words:
        assert word in done.stderr, done.stderr
    return done.stderr


def test_an_unreachable_scheduler_is_one_line_within_the_timeout(tmp_path):
    address = f"tcp://127.0.0.1:{_free_port()}"
    start = time.monotonic()
    done = _xor_on(address, tmp_path)
    _one_line(done, address, "no Dask scheduler answered within 3 s")
    assert time.monotonic() - start < 20
    assert not (tmp_path / "x").exists()  # nothing started


@pytest.mark.parametrize(
    ("address", "words"),
    [
        ("localhost", "not a scheduler address"),
        ("", "--scheduler '': not a scheduler address"),
        ("inproc://x/1/2", "an inproc address is of the process that made it"),
        ("tcp://127.0.0.1:99999", "port 99999 is out of 1..65535"),
        ("bogus://host:1", "unknown address scheme 'bogus'"),
    ],
)
def test_a_malformed_address_is_one_line(address, words, tmp_path):
    _one_line(_eant("xor", "--scheduler", address, "--out", str(tmp_path / "x")), address, words)


def test_workers_and_scheduler_together_are_refused(tmp_path):
    done = _eant("xor", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1")
    _one_line(done, "--workers N or --scheduler ADDRESS, not both")


def test_without_distributed_the_extra_is_named(tmp_path):
    code = (
        "import sys; sys.modules['distributed'] = None\n"
        "from eantlang.cli import main\n"
        "sys.exit(main(['evolve', 'xor', '--scheduler', 'tcp://127.0.0.1:1', '--out', "
        f"{str(tmp_path / 'x')!r}]))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], env=ENV, capture_output=True, text=True)
    _one_line(done, "--scheduler needs distributed", "pip install 'eantlang[dask]'")
    assert not (tmp_path / "x").exists()


@pytest.fixture
def empty_cluster():
    """A scheduler without workers, in this process."""
    with distributed.LocalCluster(
        n_workers=0, processes=False, protocol="tcp", host="127.0.0.1", dashboard_address=":0"
    ) as c:
        yield c


def test_a_scheduler_without_workers_is_one_line(empty_cluster, tmp_path):
    done = _xor_on(empty_cluster.scheduler_address, tmp_path)
    _one_line(done, empty_cluster.scheduler_address, "has no workers", "dask worker")
    assert not (tmp_path / "x").exists()


def test_the_versions_of_the_workers_are_checked(empty_cluster):
    from eantlang._version import __version__
    from eantlang.cli._cluster import check_versions
    from eantlang.cli._common import CliError

    with distributed.Client(empty_cluster) as client:
        versions = client.get_versions(packages=["eantlang"])
    address = empty_cluster.scheduler_address
    worker = {"packages": {"eantlang": __version__}}
    check_versions({**versions, "workers": {"tcp://w:1": worker}}, address)  # the same: fine
    for theirs, words in (("0.0.1", "has eantlang 0.0.1"), (None, "has no eantlang")):
        other = {"tcp://w:2": {"packages": {"eantlang": theirs}}}
        with pytest.raises(CliError, match=words) as caught:
            check_versions({**versions, "workers": {"tcp://w:1": worker, **other}}, address)
        assert "tcp://w:2" in str(caught.value) and f"install eantlang {__version__}" in str(
            caught.value
        )


def test_a_worker_with_another_eantlang_is_refused(empty_cluster, tmp_path):
    # A worker whose installed eantlang says 9.9.9: its metadata first on its path (and
    # its working directory not a source tree, whose eantlang.egg-info would come first).
    meta = tmp_path / "site" / "eantlang-9.9.9.dist-info"
    meta.mkdir(parents=True)
    (meta / "METADATA").write_text("Metadata-Version: 2.1\nName: eantlang\nVersion: 9.9.9\n")
    env = dict(ENV, PYTHONPATH=f"{tmp_path / 'site'}{os.pathsep}{ROOT}")
    worker = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "dask",
            "worker",
            empty_cluster.scheduler_address,
            "--nthreads",
            "1",
            "--no-nanny",
            "--no-dashboard",
            "--death-timeout",
            "60",
        ],
        env=env,
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
        preexec_fn=die_with_parent,
    )
    try:
        with distributed.Client(empty_cluster) as client:
            client.wait_for_workers(1, timeout=60)
        done = _xor_on(empty_cluster.scheduler_address, tmp_path)
        _one_line(done, "has eantlang 9.9.9", "install eantlang", "on every worker")
        assert not (tmp_path / "x").exists()
    finally:
        os.killpg(worker.pid, signal.SIGKILL)
        worker.wait(timeout=30)


def test_a_finished_run_resumed_with_a_scheduler_needs_no_cluster(tmp_path):
    # Nothing is computed again, so nothing connects (the address answers nobody): the
    # result line.
    out = str(tmp_path / "r")
    assert _eant("xor", "--budget", "60", "--out", out).returncode == 0
    address = f"tcp://127.0.0.1:{_free_port()}"
    done = _eant("--resume", out, "--scheduler", address)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert "; finished earlier; results in" in done.stdout
