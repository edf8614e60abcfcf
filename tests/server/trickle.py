#!/usr/bin/env python3
"""Slow clients against flexascentd (tests/server/run.sh).

  trickle.py PORT N SECONDS

Opens N connections to 127.0.0.1:PORT from the source address 127.0.0.2 (one client address),
each sending a request line and then one header line per second, never finishing its headers.
Meanwhile GET /health is asked from 127.0.0.1 every 0.25 s with a 2 s timeout.  After SECONDS
it prints one JSON line:
  opened        connections the daemon accepted (connect succeeded and was not reset at once)
  closed        of those, connections the daemon closed (EOF or reset while trickling)
  last_close    seconds after its start that the last one was closed (null if none)
  probes        /health probes sent; probes_ok: those answered 200 within 2 s
Every socket is closed before it exits; the run is bounded by SECONDS + 3 s.
"""
import json
import select
import socket
import sys
import time

port, n, seconds = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
t0 = time.monotonic()
socks = {}
for i in range(n):
    s = socket.socket()
    s.settimeout(2)
    try:
        s.bind(("127.0.0.2", 0))
        s.connect(("127.0.0.1", port))
    except OSError:
        s.close()
        continue
    s.setblocking(False)
    socks[s] = {"sent": False, "closed": None}


def probe():
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=2) as c:
            c.settimeout(2)
            c.sendall(b"GET /health HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")
            data = b""
            while True:
                chunk = c.recv(4096)
                if not chunk:
                    break
                data += chunk
            return data.startswith(b"HTTP/1.1 200")
    except OSError:
        return False


probes = probes_ok = 0
next_line = next_probe = time.monotonic()
while time.monotonic() - t0 < seconds:
    now = time.monotonic()
    alive = [s for s, st in socks.items() if st["closed"] is None]
    if now >= next_line:
        next_line = now + 1.0
        for s in alive:
            st = socks[s]
            try:
                if not st["sent"]:
                    s.send(b"GET /health HTTP/1.1\r\nHost: 127.0.0.1\r\n")
                    st["sent"] = True
                else:
                    s.send(b"X-Trickle: 1\r\n")
            except BlockingIOError:
                pass
            except OSError:
                st["closed"] = time.monotonic() - t0
    if alive:
        r, _, _ = select.select(alive, [], [], 0.05)
        for s in r:
            try:
                if not s.recv(4096):
                    socks[s]["closed"] = time.monotonic() - t0
            except BlockingIOError:
                pass
            except OSError:
                socks[s]["closed"] = time.monotonic() - t0
    else:
        time.sleep(0.05)
    if time.monotonic() >= next_probe:
        next_probe = time.monotonic() + 0.25
        probes += 1
        probes_ok += probe()

# a connection closed within the first 0.5 s was refused (over the per-address limit)
opened = [st for st in socks.values() if st["sent"] and not (st["closed"] is not None and st["closed"] < 0.5)]
closed = [st["closed"] for st in opened if st["closed"] is not None]
for s in socks:
    s.close()
print(json.dumps({"opened": len(opened), "closed": len(closed),
                  "last_close": max(closed) if closed else None,
                  "probes": probes, "probes_ok": probes_ok}))
