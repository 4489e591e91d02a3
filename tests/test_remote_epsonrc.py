"""The public client ``epsonrc`` (PyPI) drives a real ``spel serve`` process: connect, begin, go, move; then the
robot's position is read back through ``$Execute,"Print Here"``."""
from __future__ import annotations

import re
import socket
import subprocess
import sys
from types import SimpleNamespace

import pytest

epsonrc = pytest.importorskip("epsonrc")
from epsonrc import commands as rc_commands  # noqa: E402

LISTEN = re.compile(r"listening on 127\.0\.0\.1:(\d+)")


@pytest.fixture(scope="module")
def spel_serve():
    """``spel serve --port 0`` in a subprocess (one for this module); yields its port; stopped afterwards."""
    proc = subprocess.Popen([sys.executable, "-m", "spel", "serve", "--port", "0", "--idle-timeout", "30"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        port = None
        for _ in range(50):  # bounded: the log's first lines
            line = proc.stderr.readline()
            if not line:
                break
            m = LISTEN.search(line)
            if m:
                port = int(m.group(1))
                break
        assert port is not None, "spel serve did not report its port"
        yield port
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:  # pragma: no cover - a hung server
            proc.kill()
            proc.wait(10)
        proc.stderr.close()


def test_epsonrc_connect_begin_go_move(spel_serve, monkeypatch, capsys):
    monkeypatch.setattr(rc_commands, "time", SimpleNamespace(sleep=lambda s: None))  # it sleeps 1 s per send
    assert epsonrc.connect("127.0.0.1", spel_serve)
    try:
        epsonrc.begin()  # Login, SetMotorsOn,0, Speed..., Power Low ...
        epsonrc.go(300, 0, 400)  # default orientation U 0, V -90, W -90
        epsonrc.move(300, 100, 400)
        sock = rc_commands.sock
        sock.sendall(b'$Execute,"Print Here"\r\n')
        reply = b""
        while not reply.endswith(b"\r\n"):  # bounded by the client's socket timeout
            chunk = sock.recv(1024)
            assert chunk
            reply += chunk
    finally:
        rc_commands.sock.close()
    out = capsys.readouterr().out
    assert "Answer from controller: #Login,0" in out
    assert "Answer from controller: #SetMotorsOn,0" in out
    assert reply == b'#Execute,"XY(300.000, 100.000, 400.000, 0.000, -90.000, -90.000) /R /A /NF /0"\r\n'


def test_second_client_sees_the_same_robot(spel_serve, monkeypatch):
    """One controller state for every connection: a motion made on one is seen by the next."""
    monkeypatch.setattr(rc_commands, "time", SimpleNamespace(sleep=lambda s: None))
    assert epsonrc.connect("127.0.0.1", spel_serve)
    epsonrc.send("Login")
    epsonrc.send("SetMotorsOn,0")
    epsonrc.go(250, -50, 350)
    rc_commands.sock.close()
    with socket.create_connection(("127.0.0.1", spel_serve), timeout=10) as s:
        f = s.makefile("rwb")
        f.write(b'$Login\r\n$Execute,"Print Here"\r\n')
        f.flush()
        assert f.readline() == b"#Login,0\r\n"
        assert f.readline() == b'#Execute,"XY(250.000, -50.000, 350.000, 0.000, -90.000, -90.000) /R /A /NF /0"\r\n'
