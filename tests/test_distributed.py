"""Many runs on many machines (SPEC §5): the same results, in the same order, whatever runs them.

One local Dask cluster of two worker processes serves the module (``--dask`` and ``client=``);
``--workers 2`` starts its own, as a user's call does. The workers work in another folder than
the test, so that a path a case names relative to its file must have been resolved before the
case was shipped.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import runout
from runout.cli import main
from runout.distributed import chunked

distributed = pytest.importorskip("distributed")

CASES = Path(__file__).resolve().parent.parent / "cases"
SPIRAL = str(CASES / "example2-frictional-spiral.yaml")
PROFILE = [[0, 120], [80, 60], [200, 15], [320, 0], [420, 5], [600, 30]]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A scheduler and two worker processes of one thread each, working in a folder of their own."""
    folder = tmp_path_factory.mktemp("workers")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as local, distributed.Client(local) as client:  # fmt: skip
        client.run(os.chdir, str(folder))
        yield client


def invoke(*args, env=None):
    return CliRunner().invoke(main, [str(arg) for arg in args], env=env)


def profile_cases(count: int, bad: int) -> str:
    """``count`` profile cases (µ and the release varied) with an invalid one before case ``bad``."""
    documents = []
    for index in range(count):
        if index == bad:
            documents.append("name: bad\ntrack: {profile: {points: [[0, 10], [5, 0]]}}\nfriction: {mu: -1}\n")
        mu, release = 0.15 + 0.3 * (index % 17) / 16, 5.0 + (index % 7) * 4.0
        documents.append(
            f"name: case {index}\ntrack: {{profile: {{points: {PROFILE}}}}}\nrelease: {{x: {release}}}\n"
            f"friction: {{mu: {mu:.4f}}}\n"
        )
    return "---\n".join(documents)


def test_simulate_gives_the_same_rows_and_the_same_error_on_one_or_two_workers_or_a_cluster(tmp_path, cluster):
    path = tmp_path / "many.yaml"
    path.write_text(profile_cases(300, bad=150))
    runs = {
        "one": invoke("simulate", path, "--format", "jsonl", "--workers", 1),
        "two": invoke("simulate", path, "--format", "jsonl", "--workers", 2),
        "cluster": invoke("simulate", path, "--format", "jsonl", "--dask", cluster.scheduler.address),
    }
    for run in runs.values():
        assert run.exit_code == 1, run.output
        assert (
            run.stderr == f"error: {path}: document 151: friction.mu: -1 is out of range: a friction coefficient >= 0\n"
        )
    rows = [json.loads(line) for line in runs["one"].stdout.splitlines()]
    assert [row["name"] for row in rows] == [f"case {index}" for index in range(300)]
    assert runs["two"].stdout == runs["one"].stdout
    assert runs["cluster"].stdout == runs["one"].stdout
    assert len({row["stop"]["x"] for row in rows}) > 50  # the cases differ


def test_a_case_the_engine_refuses_is_the_same_error_from_a_worker(cluster):
    """Voellmy's law on a spiral has no exact method: that case's error comes back in its place."""
    cases = runout.read_cases(SPIRAL) * 5
    cases[2:3] = runout.read_cases(str(CASES / "voellmy-rock-avalanche.yaml"))
    here = runout.simulate(cases, method="exact", errors="return")
    there = runout.simulate(cases, method="exact", errors="return", client=cluster)
    assert [type(item).__name__ for item in there] == ["Result"] * 2 + ["SimulationError"] + ["Result"] * 2
    assert there == here
    assert str(there[2]) == str(here[2]) and "--method exact" in str(there[2])


def test_probabilistic_gives_the_same_json_on_one_or_two_workers_or_a_cluster(tmp_path, cluster, monkeypatch):
    """4,000 samples: four chunks, run in this process, by two local workers, or by the cluster,
    whose workers work in another folder: the profile's CSV file, named relative to the case file,
    is read there by every sample (its case is built again from its document)."""
    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "ground.csv").write_text("x,z\n" + "\n".join(f"{x},{z}" for x, z in PROFILE) + "\n")
    (folder / "valley.yaml").write_text(
        "name: valley\ntrack: {profile: {csv: ground.csv}}\nrelease: {x: 10.0}\nfriction: {mu: 0.3}\n"
        "uncertain:\n  friction.mu: {dist: normal, mean: 0.3, sd: 0.04}\n"
        "  release.x: {dist: uniform, low: 5, high: 30}\n"
    )
    monkeypatch.chdir(tmp_path)
    common = ("probabilistic", "study/valley.yaml", "--samples", 4000, "--seed", 7, "--beyond", 350, "--format", "json")
    one = invoke(*common, "--workers", 1)
    two = invoke(*common, "--workers", 2)
    on_cluster = invoke(*common, env={"RUNOUT_DASK": cluster.scheduler.address})
    assert one.exit_code == 0, one.output
    record = json.loads(one.stdout)[0]
    assert (record["samples"], record["stats"]["L"]["count"]) == (4000, 4000)
    assert two.stdout == one.stdout
    assert on_cluster.exit_code == 0, on_cluster.output
    assert on_cluster.stdout == one.stdout


def test_a_study_on_workers_is_the_study_here(cluster):
    case = runout.case_from_dict({
        "track": {"profile": {"points": PROFILE}}, "release": {"x": 10.0}, "friction": {"mu": 0.3},
        "uncertain": {"friction.mu": {"dist": "uniform", "low": 0.2, "high": 0.4}},
    })  # fmt: skip
    here = runout.monte_carlo(case, 1500, seed=3, lhs=True)
    there = runout.monte_carlo(case, 1500, seed=3, lhs=True, client=cluster)
    assert there.values([300.0]) == here.values([300.0])
    assert (there.draws == here.draws).all()
    assert there.results[1400].case == here.results[1400].case  # built again from its draws where it is read
    assert there.results[1400].to_dict() == here.results[1400].to_dict()


def test_a_sweep_on_workers_is_the_sweep_here(cluster):
    (case,) = runout.read_cases(str(CASES / "voellmy-rock-avalanche.yaml"))
    values = [100.0, -5.0, 500.0, 2000.0]  # -5: a value the case refuses, in its row
    here = runout.sweep(case, "friction.xi", values, errors="return")
    there = runout.sweep(case, "friction.xi", values, errors="return", client=cluster)
    assert there == here
    assert isinstance(there[1], runout.CaseError)
    mus = [0.1 * step for step in range(1, 9)]
    assert runout.sweep_mu(case, mus, client=cluster) == runout.sweep_mu(case, mus)


def varied_cases(count: int) -> list:
    """Spirals, circles and planes at random, every µ regime, some released with a speed."""
    rng, cases = np.random.default_rng(22), []
    for index in range(count):
        kind, mu = ("spiral", "circle", "plane")[index % 3], float(rng.uniform(0.0, 0.9))
        if kind == "plane":
            document = {"track": {"plane": {"slope_deg": float(rng.uniform(10, 80)), "height": 300.0}}}
        else:
            shape = {"a": float(rng.uniform(50, 500)), "k": float(rng.uniform(-1, 2))}
            track = {"spiral": shape} if kind == "spiral" else {"circle": {"radius": shape["a"]}}
            document = {
                "track": track,
                "release": {"slope_deg": float(rng.uniform(10, 90)), "v0": float(rng.uniform(0, 5))},
            }
        cases.append(runout.case_from_dict({**document, "friction": {"mu": mu}}, name=f"case {index}"))
    return cases


@pytest.mark.parametrize("method", ["exact", "curvature"])
def test_a_case_gives_the_same_numbers_whatever_cases_share_its_batch(method):
    """How many workers there are decides how the cases are shared out in batches: a case's
    record must not depend on it, to the last bit (the exact method's did, before its quadrature
    was summed lane by lane and its Newton iterates frozen once converged)."""
    cases = varied_cases(90)
    whole = [item.to_dict() for item in runout.simulate(cases, method=method)]
    sevens = [
        item.to_dict() for start in range(0, 90, 7) for item in runout.simulate(cases[start : start + 7], method=method)
    ]
    alone = [runout.simulate(case, method=method).to_dict() for case in cases[:30]]
    assert sevens == whole
    assert alone == whole[:30]


def test_chunks_share_the_cases_out_among_the_workers():
    assert [len(chunk) for chunk in chunked(range(300), 2, 1024)] == [150, 150]
    assert [len(chunk) for chunk in chunked(range(5), 4, 1024)] == [2, 2, 1]
    assert [len(chunk) for chunk in chunked(range(2500), 1, 1024)] == [1024, 1024, 452]
    assert [len(chunk) for chunk in chunked(range(4200), 2, 1024)] == [1024] * 4 + [104]
    assert list(chunked([], 2, 1024)) == []


def test_without_the_options_no_dask_is_imported():
    code = (
        "import json, sys; from click.testing import CliRunner; from runout.cli import main;"
        f"result = CliRunner().invoke(main, ['simulate', {SPIRAL!r}, '--format', 'json']);"
        "print(json.dumps([result.exit_code, sorted(m for m in ('dask', 'distributed') if m in sys.modules)]))"
    )
    output = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert json.loads(output) == [0, []]


def test_without_dask_the_options_say_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed raises ImportError
    for option in (["--workers", "2"], ["--dask", "tcp://127.0.0.1:8786"]):
        result = invoke("simulate", SPIRAL, *option)
        assert result.exit_code == 2
        named = "--workers 2" if option[0] == "--workers" else "--dask"
        hint = "running on workers needs Dask (dask.distributed): pip install 'runout[dask]'"
        assert result.stderr.splitlines() == [f"Error: {named}: {hint}"]


def test_an_unreachable_scheduler_is_a_usage_error_within_seconds():
    start = time.perf_counter()
    result = invoke("probabilistic", str(CASES / "uncertain-spiral.yaml"), "--dask", "tcp://127.0.0.1:9")
    assert time.perf_counter() - start < 1.0  # refused: at once (the client tried for its 5 s)
    assert result.exit_code == 2
    refused = "no Dask scheduler answered at tcp://127.0.0.1:9: the connection was refused"
    assert result.stderr == f"Error: --dask: {refused}\n"
    for address in ("http://example.org", "no port"):
        result = invoke("simulate", SPIRAL, "--dask", address)
        assert result.exit_code == 2
        assert "is not a scheduler address" in result.stderr


def _answer_as_a_web_server(server):
    """Answer every connection to ``server`` as a web server would, until the test closes it."""
    while True:
        try:
            connection, _ = server.accept()
        except OSError:  # closed
            return
        connection.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n" * 4)
        connection.close()


def test_a_web_server_at_the_address_is_no_scheduler():
    """The dashboard's port instead of the scheduler's: what a web server answers was read as a
    frame of 3 EiB (MemoryError), an internal error with exit 1."""
    import threading

    with socket.create_server(("127.0.0.1", 0)) as server:
        threading.Thread(target=_answer_as_a_web_server, args=(server,), daemon=True).start()
        address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
        result = invoke("simulate", SPIRAL, "--dask", address)
    assert result.exit_code == 2
    assert result.stderr.startswith(f"Error: --dask: what answered at {address} is not a Dask scheduler")


def test_a_listener_that_says_nothing_is_no_scheduler_within_the_timeout():
    """Something accepts the connection and never answers: Dask's client waited for its handshake
    for minutes. The command runs in a process of its own, so that the old wait cannot hang the tests."""
    from runout.distributed import CONNECT_TIMEOUT

    with socket.create_server(("127.0.0.1", 0)) as silent:  # listens, accepts (the kernel does), says nothing
        address = f"tcp://127.0.0.1:{silent.getsockname()[1]}"
        command = [str(Path(sys.executable).with_name("runout")), "simulate", SPIRAL, "--dask", address]
        start = time.perf_counter()
        try:
            done = subprocess.run(command, capture_output=True, text=True, timeout=CONNECT_TIMEOUT + 25)
        except subprocess.TimeoutExpired:
            pytest.fail(f"--dask {address}: no answer after {CONNECT_TIMEOUT + 25:g} s")
        elapsed = time.perf_counter() - start
    assert done.returncode == 2
    assert done.stderr.startswith(f"Error: --dask: no Dask scheduler answered at {address} within 5 s")
    assert elapsed < CONNECT_TIMEOUT + 5  # the timeout, the command's start and a margin for a busy machine


def test_workers_and_dask_together_are_refused():
    result = invoke("simulate", SPIRAL, "--workers", 2, "--dask", "tcp://x:1")
    assert result.exit_code == 2 and "give --workers or --dask, not both" in result.stderr
    result = invoke("simulate", SPIRAL, "--workers", 0)
    assert result.exit_code == 2 and "--workers" in result.stderr


def _die_once(marker: str, chunk: list) -> list:
    """The chunk doubled, in a worker that dies (its process ends) the first time a chunk holding 5 comes."""
    if 5 in chunk and not os.path.exists(marker):
        Path(marker).touch()
        os._exit(1)
    return [2 * item for item in chunk]


def test_a_worker_that_dies_costs_its_chunk_a_retry_and_no_result(tmp_path):
    """Local workers are forked (on Linux) from this process; the one Dask starts again after a
    death is spawned, and runs the lost chunk again."""
    import functools

    from runout.distributed import local_client, ordered

    marker = str(tmp_path / "died")
    with local_client(2) as client:
        chunks = [list(range(start, start + 4)) for start in range(0, 40, 4)]
        found = [item for chunk in ordered(functools.partial(_die_once, marker), chunks, client) for item in chunk]
        assert found == [2 * item for item in range(40)]
        assert os.path.exists(marker)  # a worker died
        client.wait_for_workers(2, timeout=30)  # and another takes its place


def test_ctrl_c_stops_the_local_workers(tmp_path):
    """Ctrl-C reaches the whole process group, the workers too: the call ends them, at once and
    without a traceback (each worker printed its own, and the call took 4 s more to end)."""
    import signal

    import psutil

    case = tmp_path / "slow.yaml"
    case.write_text(
        f"track: {{profile: {{points: {PROFILE}}}}}\nrelease: {{x: 10.0}}\nfriction: {{mu: 0.3}}\n"
        "uncertain: {friction.mu: {dist: uniform, low: 0.2, high: 0.4}}\n"
    )
    command = [str(Path(sys.executable).with_name("runout")), "probabilistic", str(case), "--samples", "10000000"]
    process = subprocess.Popen(
        [*command, "--workers", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    parent = psutil.Process(process.pid)
    deadline = time.monotonic() + 60
    while len(parent.children(recursive=True)) < 2 and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(1.0)  # the workers at their chunks
    workers = parent.children(recursive=True)
    assert len(workers) >= 2
    interrupted = time.monotonic()
    os.killpg(process.pid, signal.SIGINT)  # as a terminal sends it
    _, stderr = process.communicate(timeout=30)
    assert time.monotonic() - interrupted < 3.0
    assert process.returncode == 1
    assert stderr.strip() == "Aborted!"
    gone, alive = psutil.wait_procs(workers, timeout=15)
    assert alive == []


def test_local_workers_keep_one_native_thread_each():
    """Forked workers inherit this process's OpenBLAS pool, a thread a core: two of them on two
    cores made the exact method 1.5–2× slower. Each is limited to one thread, as a spawned one is."""
    from threadpoolctl import threadpool_info

    from runout.distributed import local_client

    with local_client(2) as client:
        pools = client.run(threadpool_info)
    assert len(pools) == 2
    assert all(pool["num_threads"] == 1 for worker in pools.values() for pool in worker)
    assert any(pool["internal_api"] == "openblas" for worker in pools.values() for pool in worker)


class _Finished:
    """A chunk's result, ready (a stand-in for a Dask future)."""

    def __init__(self, value):
        self.value = value

    def result(self):
        return self.value


class _LastFirst:
    """A stand-in for ``distributed.as_completed`` giving the newest future first: the chunk
    sent first is the last of those in flight to be done (a slow chunk, a worker lost)."""

    def __init__(self):
        self.futures = []

    def add(self, future):
        self.futures.append(future)

    def __next__(self):
        return self.futures.pop()


class _Client:
    """A stand-in for a client of two workers, doing each chunk as it is sent."""

    def nthreads(self):
        return {"a": 1, "b": 1}

    def submit(self, function, chunk, pure):
        return _Finished(function(chunk))

    def cancel(self, futures):
        pass


def test_chunks_done_in_any_order_come_back_in_order_and_none_is_lost(monkeypatch):
    """Every chunk in flight done at once, the first last: the chunks not yet sent must still be
    sent (they were not: a slow first chunk ended the call early, silently, with the results so far)."""
    from runout.distributed import ordered

    monkeypatch.setattr(distributed, "as_completed", _LastFirst)
    chunks = [list(range(start, start + 4)) for start in range(0, 40, 4)]
    found = [item for chunk in ordered(lambda chunk: [2 * item for item in chunk], chunks, _Client()) for item in chunk]
    assert found == [2 * item for item in range(40)]


def test_a_broken_pipe_on_workers_ends_quietly(tmp_path):
    """``| head -1`` closes the output: the call ends with status 0 and nothing on stderr (the
    chunks' generator, finalised after the client had closed, printed a traceback)."""
    documents = profile_cases(2100, bad=2500)
    path = tmp_path / "many.yaml"
    path.write_text(documents)
    runout_command = str(Path(sys.executable).with_name("runout"))
    shell = f"{runout_command} simulate {path} --format csv --workers 2 | head -1"
    done = subprocess.run(["bash", "-c", f"set -o pipefail; {shell}"], capture_output=True, text=True, timeout=120)
    assert done.stdout.startswith("name,")
    assert done.stderr == ""
    assert done.returncode == 0


def test_local_workers_say_nothing_while_another_cluster_holds_dasks_port(tmp_path):
    """Another Dask on the machine holds port 8787 (its dashboard): the local cluster's scheduler,
    which serves its health pages whatever the dashboard, warned on stderr that the port was
    taken (in the middle of a run's output, and so in a script's error log)."""
    import socket

    holder = socket.socket()
    holder.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        holder.bind(("", 8787))
        holder.listen()
    except OSError:  # another cluster holds it already: the case in point
        pass
    path = tmp_path / "many.yaml"
    path.write_text(profile_cases(20, bad=99))
    runout_command = str(Path(sys.executable).with_name("runout"))
    with holder:
        done = subprocess.run(
            [runout_command, "simulate", str(path), "--format", "csv", "--workers", "2"],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
    assert done.returncode == 0
    assert done.stderr == ""
    assert done.stdout.count("\n") == 21


def test_more_workers_than_cores_are_as_many_as_the_cores_with_a_note(monkeypatch):
    """``--workers 500`` on two cores started 500 processes, silently, for over 30 s."""
    monkeypatch.setattr("runout.cli.workers._cores", lambda: 2)
    result = invoke("simulate", SPIRAL, "--format", "json", "--workers", 5)
    assert result.exit_code == 0
    assert result.stderr.splitlines() == ["note: --workers 5: this machine has 2 cores, and runs a worker on each"]
    assert json.loads(result.stdout) == json.loads(invoke("simulate", SPIRAL, "--format", "json").stdout)


def test_a_client_that_fails_to_start_leaves_nothing_to_close_later(monkeypatch):
    """A client that failed to start closes itself when it is collected; collected inside the next
    cluster's start, which holds the lock its close waits for, it hung the process for good (the
    test suite, once). Past the handshake's check (a web server answers it now), the failure is
    Dask's client's own: it must be collected before the error reaches the caller."""
    import gc
    import threading

    import distributed

    from runout import distributed as workers

    monkeypatch.setattr(workers, "_refuse_if_silent", lambda address, timeout: None)
    with socket.create_server(("127.0.0.1", 0)) as server:
        threading.Thread(target=_answer_as_a_web_server, args=(server,), daemon=True).start()
        gc.disable()  # as between two of the collector's runs
        try:
            before = {id(item) for item in gc.get_objects() if isinstance(item, distributed.Client)}  # others' clients
            with pytest.raises(workers.SchedulerUnreachable):
                workers.connect(f"tcp://127.0.0.1:{server.getsockname()[1]}")
            left = [
                item for item in gc.get_objects() if isinstance(item, distributed.Client) and id(item) not in before
            ]
        finally:
            gc.enable()
    assert left == []
