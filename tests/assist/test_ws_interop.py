#!/usr/bin/env python3
"""The knowledge base's WebSocket endpoint against an independent client (python3-websockets).

Starts `mobimo kb serve` on free ports, subscribes with the `websockets` library, writes over
HTTP, and checks: the hello message, the change frame (equal to GET /changes), ping/pong, a
fragmented client message that the server must accept, the close handshake initiated by the
client (1000 echoed), and close 1001 when the server gets SIGTERM. Exit 77 (CTest: skipped)
when the library is missing.

usage: test_ws_interop.py MOBIMO_CLI REPOSITORY_ROOT
"""
import asyncio
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import urllib.request

try:
    import websockets
except ImportError:
    print("python3-websockets is not installed: skipped")
    sys.exit(77)


def http(method, url, body=None, token=None):
    request = urllib.request.Request(url, method=method,
                                     data=None if body is None else body.encode())
    if token:
        request.add_header("Authorization", "Bearer " + token)
    with urllib.request.urlopen(request, timeout=10) as reply:
        return reply.status, json.loads(reply.read())


async def session(base, ws_url, token):
    async with websockets.connect(ws_url + "/changes") as ws:
        hello = json.loads(await asyncio.wait_for(ws.recv(), 10))
        assert hello["op"] == "hello" and hello["backlog"] == 0, hello
        revision = hello["revision"]
        # one write, one change frame, equal to what GET /changes says
        status, _ = http("PATCH", base + "/objects/g2",
                         '{"attributes":{"position":"couch-table"}}', token)
        assert status == 200, status
        change = json.loads(await asyncio.wait_for(ws.recv(), 10))
        _, log = http("GET", base + "/changes?since=%d" % revision)
        assert log["changes"] == [change], (log, change)
        assert change["revision"] == revision + 1, change
        # ping/pong through the library's own implementation
        pong = await ws.ping(b"interop")
        await asyncio.wait_for(pong, 10)
        # a fragmented text message (accepted and ignored by the server), then still alive
        await ws.send(["frag", "mented"])
        await asyncio.wait_for(await ws.ping(), 10)
        await ws.close(code=1000, reason="done")
        assert ws.close_code == 1000, ws.close_code


async def server_going_away(ws_url, server):
    async with websockets.connect(ws_url + "/changes?since=0") as ws:
        hello = json.loads(await asyncio.wait_for(ws.recv(), 10))
        for _ in range(hello["backlog"]):
            await asyncio.wait_for(ws.recv(), 10)
        server.send_signal(signal.SIGTERM)
        try:
            while True:
                await asyncio.wait_for(ws.recv(), 10)
        except websockets.ConnectionClosed as closed:
            code = closed.rcvd.code if getattr(closed, "rcvd", None) else closed.code
            assert code == 1001, code


def main():
    cli, root = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as tmp:
        token = "interop-token"
        with open(os.path.join(tmp, "token"), "w") as f:
            f.write(token + "\n")
        ready = os.path.join(tmp, "ready.json")
        with open(ready, "w") as out, open(os.path.join(tmp, "server.log"), "w") as log:
            server = subprocess.Popen(
                [cli, "kb", "serve", "--db", os.path.join(tmp, "kb.sqlite"), "--port", "0",
                 "--ws-port", "0", "--token-file", os.path.join(tmp, "token"),
                 "--problem", "scenes/assist/domestic-s5.pddl", "--json"],
                cwd=root, stdout=out, stderr=log)
        try:
            info = None
            for _ in range(200):
                try:
                    with open(ready) as f:
                        info = json.load(f)
                    break
                except (ValueError, OSError):
                    time.sleep(0.05)
            assert info, "the server did not report its ports"
            base = "http://127.0.0.1:%d" % info["port"]
            ws_url = "ws://127.0.0.1:%d" % info["ws_port"]
            asyncio.run(session(base, ws_url, token))
            asyncio.run(server_going_away(ws_url, server))
            assert server.wait(timeout=20) == 0
        finally:
            if server.poll() is None:
                server.kill()
    print("websocket interop: hello, change frame, ping/pong, fragments, close 1000, close 1001")


if __name__ == "__main__":
    main()
