"""The language server attacked over its stdio, as an editor talks to it: every request
gets an answer (a result or an error, never silence or a traceback), a clean shutdown and
exit ends ``eant lsp`` with 0 and an exit without shutdown with 1 (the protocol's rule)."""

from __future__ import annotations

import contextlib
import json
import os
import queue
import subprocess
import sys
import threading
from pathlib import Path

import pytest

pytest.importorskip("pygls")

EANT = Path(sys.executable).with_name("eant")


class Client:
    """A minimal JSON-RPC client over the server's stdin and stdout."""

    def __init__(self, cwd: Path) -> None:
        env = {k: v for k, v in os.environ.items() if k != "EANT_DEBUG"}
        self.p = subprocess.Popen(
            [str(EANT), "lsp"],
            cwd=cwd,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=env,
        )
        self.messages: queue.Queue = queue.Queue()
        self.next_id = 0
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        out = self.p.stdout
        while True:
            headers = {}
            while True:
                line = out.readline()
                if not line:
                    return
                if line in (b"\r\n", b"\n"):
                    break
                key, _, value = line.decode("ascii").partition(":")
                headers[key.strip().lower()] = value.strip()
            body = out.read(int(headers["content-length"]))
            self.messages.put(json.loads(body))

    def send(self, message: dict) -> None:
        body = json.dumps({"jsonrpc": "2.0", **message}).encode("utf-8")
        self.p.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.p.stdin.flush()

    def request(self, method: str, params: dict | None, timeout: float = 20) -> dict:
        self.next_id += 1
        ident = self.next_id
        self.send({"id": ident, "method": method, "params": params})
        while True:
            message = self.messages.get(timeout=timeout)
            if message.get("id") == ident and "method" not in message:
                return message

    def notify(self, method: str, params: dict | None = None) -> None:
        self.send({"method": method, "params": params})

    def initialize(self) -> None:
        r = self.request("initialize", {"processId": None, "rootUri": None, "capabilities": {}})
        assert "result" in r, r
        self.notify("initialized", {})

    def open(self, uri: str, text: str) -> None:
        self.notify(
            "textDocument/didOpen",
            {"textDocument": {"uri": uri, "languageId": "eant", "version": 1, "text": text}},
        )

    def finish(self, timeout: float = 20) -> tuple[int, str]:
        with contextlib.suppress(OSError):
            self.p.stdin.close()
        try:
            self.p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.p.kill()
            self.p.wait(timeout=10)
        return self.p.returncode, self.p.stderr.read().decode("utf-8", "replace")


@pytest.fixture
def client(tmp_path):
    c = Client(tmp_path)
    yield c
    if c.p.poll() is None:
        c.p.kill()
        c.p.wait(timeout=10)


def test_shutdown_then_exit_is_status_0_and_silent(client):
    client.initialize()
    assert client.request("shutdown", None)["result"] is None
    client.notify("exit")
    status, err = client.finish()
    assert status == 0, err
    assert "internal error" not in err and "Traceback" not in err, err


def test_exit_without_shutdown_is_status_1(client):
    client.initialize()
    client.notify("exit")
    status, err = client.finish()
    assert status == 1, err
    assert "internal error" not in err and "Traceback" not in err, err


def _hover(client, uri, line=0, character=1):
    return client.request(
        "textDocument/hover",
        {"textDocument": {"uri": uri}, "position": {"line": line, "character": character}},
    )


def test_a_request_on_an_unopened_document_is_answered(client, tmp_path):
    client.initialize()
    missing = (tmp_path / "nowhere.eant").as_uri()
    r = _hover(client, missing)
    assert r.get("result") is None and "Traceback" not in json.dumps(r), r
    fifo = tmp_path / "pipe.eant"
    os.mkfifo(fifo)
    r = _hover(client, fifo.as_uri())  # would block the whole server if it were read
    assert r.get("result") is None, r
    client.open("file:///x.eant", "N0/2 Ix Iy\n")
    assert _hover(client, "file:///x.eant")["result"] is not None  # still serving


def test_a_lone_surrogate_breaks_no_request(client):
    client.initialize()
    uri = "file:///s.eant"
    client.open(uri, "# \ud800 a comment\nN0/2 Ix Iy # \udfff\n")
    assert "result" in _hover(client, uri, 1, 1)
    r = client.request("textDocument/semanticTokens/full", {"textDocument": {"uri": uri}})
    assert "result" in r and r["result"]["data"], r


@pytest.mark.parametrize(
    ("line", "character"), [(10**6, 0), (0, 10**6), (2**31 - 1, 2**31 - 1), (1, 0)]
)
def test_positions_out_of_range_are_answered(client, line, character):
    client.initialize()
    uri = "file:///p.eant"
    client.open(uri, "N0/2 Ix Iy\n")
    for method in ("textDocument/hover", "textDocument/definition", "textDocument/references"):
        params = {"textDocument": {"uri": uri}, "position": {"line": line, "character": character}}
        if method.endswith("references"):
            params["context"] = {"includeDeclaration": True}
        r = client.request(method, params)
        assert "result" in r or "error" in r, r


def test_a_huge_id_is_a_diagnostic(client):
    client.initialize()
    uri = "file:///big.eant"
    client.open(uri, f"N{'1' * 5000}/1 Ix\n")
    while True:
        message = client.messages.get(timeout=20)
        if message.get("method") == "textDocument/publishDiagnostics":
            break
    (d,) = message["params"]["diagnostics"]
    assert d["code"] == "too-long" and "5,000 digits" in d["message"]
    assert d["range"]["start"] == {"line": 0, "character": 0}
    assert "result" in _hover(client, uri, 0, 1)
    for method in ("textDocument/definition", "textDocument/references"):
        params = {"textDocument": {"uri": uri}, "position": {"line": 0, "character": 2}}
        if method.endswith("references"):
            params["context"] = {"includeDeclaration": True}
        r = client.request(method, params)
        assert "result" in r, r  # the id is no id: nothing to find, no error
