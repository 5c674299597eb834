#!/usr/bin/python3
"""HPACK header bombs (CVE-2023-33953: gRPC's HPACK parser buffered and
parsed without bound) and half-open HTTP/2 floods on the gRPC port.

Attackers connect from 127.0.0.2 and up; a probe from 127.0.0.1 must keep
getting a normal Solve answered within 1 s, during and after, and ikd's RSS
must stay within --max-memory-mb 128 plus 64 MiB.
"""

import os
import struct
import sys
import threading
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import attackutil as au  # noqa: E402
from attackutil import ecoutil  # noqa: E402

import hpack  # noqa: E402  (python3-h2 depends on python3-hpack)

ATTACKERS = 4
ATTACK_SECONDS = float(os.environ.get("IK_ATTACK_SECONDS", "8"))
HEADERS, CONTINUATION = 0x1, 0x9
END_STREAM, END_HEADERS = 0x1, 0x4


def frame(kind, flags, stream, payload):
    return (struct.pack(">I", len(payload))[1:] +
            bytes([kind, flags]) + struct.pack(">I", stream) + payload)


def header_bomb(source_ip, address, seconds, headers_per_stream=2000,
                chunk=64):
    """Streams whose header block is `headers_per_stream` small headers,
    sent as one HEADERS frame and a long chain of `chunk`-byte CONTINUATION
    frames. Returns (streams sent, connections opened)."""
    encoder = hpack.Encoder()
    give_up = time.monotonic() + seconds
    sent = connections = 0
    client = None
    stream = 1
    while time.monotonic() < give_up:
        if client is None:
            try:
                client = au.RawH2(source_ip, address)
                connections += 1
                stream = 1
            except OSError:
                time.sleep(0.05)
                continue
        base = client.request_headers()
        block = encoder.encode(
            base + [(f"x-bomb-{i % 50}", str(i)) for i in
                    range(headers_per_stream)])
        chunks = [block[i:i + chunk] for i in range(0, len(block), chunk)]
        data = frame(HEADERS, 0, stream, chunks[0])
        for i, piece in enumerate(chunks[1:], 1):
            last = i == len(chunks) - 1
            data += frame(CONTINUATION, END_HEADERS if last else 0, stream,
                          piece)
        try:
            client.sock.sendall(data)
            sent += 1
            stream += 2
            alive = client.drain()
        except OSError:
            alive = False
        if not alive or stream > 2**30:
            client.close()
            client = None
            encoder = hpack.Encoder()
    if client is not None:
        client.close()
    return sent, connections


class HeaderBombTest(unittest.TestCase):
    def test_header_bomb_is_refused_in_bounded_memory(self):
        with ecoutil.Ikd(["--max-memory-mb", str(au.MAX_MEMORY_MB)]) as ikd:
            pid = ikd.process.pid
            au.probe(ikd.grpc_address)
            peak = [au.rss_mib(pid)]
            done = threading.Event()

            def sample():
                while not done.wait(0.05):
                    peak[0] = max(peak[0], au.rss_mib(pid))

            sampler = threading.Thread(target=sample, daemon=True)
            sampler.start()
            with au.Prober(ikd.grpc_address) as prober:
                results = au.run_attackers(
                    header_bomb,
                    [(au.attacker_address(i), ikd.grpc_address,
                      ATTACK_SECONDS) for i in range(ATTACKERS)])
                time.sleep(1.0)
            done.set()
            sampler.join(5)
            sent = sum(r[0] for r in results)
            print(f"header bomb: {sent} streams of 2000 headers over "
                  f"{sum(r[1] for r in results)} connections; peak RSS "
                  f"{peak[0]:.0f} MiB; probe {len(prober.times)} ok, worst "
                  f"{prober.worst() * 1000:.0f} ms; failures "
                  f"{prober.failures}")
            self.assertGreater(sent, 0)
            self.assertEqual(prober.failures, [])
            self.assertLess(prober.worst(), au.PROBE_DEADLINE_SECONDS)
            self.assertLess(peak[0], au.MAX_MEMORY_MB + au.RSS_ALLOWANCE_MIB)
            # gRPC refuses the oversized header blocks (over its 8 KiB
            # metadata limit); the calls gRPC still hands to ikd carry no
            # request, and are answered CANCELLED without being parsed.
            samples = ikd.scrape()
            codes = {l["code"]: v for n, l, v in samples
                     if n == "ik_rpc_requests_total" and
                     l.get("method") == "solve" and v > 0}
            print(f"solve codes after the bomb: {codes}")
            self.assertEqual(codes.get("ok"), len(prober.times) + 1)
            self.assertEqual(set(codes) - {"ok", "cancelled"}, set())
            au.probe(ikd.grpc_address)

    def test_half_open_flood_is_closed_at_the_handshake_deadline(self):
        # Connections that send the 24-byte preface and nothing more.
        with ecoutil.Ikd(["--max-memory-mb", str(au.MAX_MEMORY_MB),
                          "--handshake-timeout-seconds", "2",
                          "--max-connections-per-client", "50"]) as ikd:
            pid = ikd.process.pid
            baseline_fds = au.open_fds(pid)
            with au.Prober(ikd.grpc_address) as prober:
                conns = []
                for a in range(ATTACKERS):
                    for _ in range(60):
                        try:
                            sock = au.connect_from(au.attacker_address(a),
                                                   ikd.grpc_address)
                            sock.sendall(b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n")
                            conns.append(sock)
                        except OSError:
                            pass
                self.assertTrue(au.wait_until(
                    lambda: au.metric(ikd, "ik_connections_closed_total",
                                      frontend="grpc",
                                      reason="handshake_timeout") >=
                    ATTACKERS * 50, 6))
                self.assertGreater(
                    au.metric(ikd, "ik_connections_closed_total",
                              frontend="grpc",
                              reason="max_connections_per_client"), 0)
                for sock in conns:
                    sock.close()
            self.assertEqual(prober.failures, [])
            self.assertLess(prober.worst(), au.PROBE_DEADLINE_SECONDS)
            self.assertTrue(au.wait_until(
                lambda: au.metric(ikd, "ik_connections",
                                  frontend="grpc") == 0, 5))
            self.assertTrue(au.wait_until(
                lambda: au.open_fds(pid) <= baseline_fds + 2, 5))
            au.probe(ikd.grpc_address)


if __name__ == "__main__":
    au.main()
