#!/usr/bin/python3
"""Connection floods on the gRPC port (CVE-2023-4785: gRPC 1.51's TCP server
stops accepting for good after an accept4 error such as EMFILE).

ikd runs under `prlimit --nofile=N:N`, so it cannot raise its descriptor
limit. Attackers connect from 127.0.0.2 and up; a probe from 127.0.0.1 must
keep getting a normal Solve answered within 1 s, during and after.
"""

import os
import socket
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import attackutil as au  # noqa: E402
from attackutil import ecoutil  # noqa: E402

ATTACKERS = 10


def prlimit(nofile):
    return ["prlimit", f"--nofile={nofile}:{nofile}", "--"]


def open_many(count_per_address, address, preface=False):
    """count_per_address connections from each attacker address (refused
    ones included: the kernel completes the handshake before ikd decides)."""
    conns = []
    for a in range(ATTACKERS):
        for _ in range(count_per_address):
            try:
                if preface:
                    conns.append(au.RawH2(au.attacker_address(a), address))
                else:
                    conns.append(au.connect_from(au.attacker_address(a),
                                                 address))
            except OSError:
                pass  # refused or reset by ikd: that is the point
    return conns


def close_all(conns):
    for c in conns:
        c.close()


class ConnectionFloodTest(unittest.TestCase):
    def test_caps_keep_the_probe_answered_and_descriptors_come_back(self):
        # nofile 256: --max-connections defaults to (256 - 64) / 2 = 96. Ten
        # attackers at up to 30 each fill it: the probe gets in because the
        # oldest connection still in its handshake makes room.
        with ecoutil.Ikd(["--max-memory-mb", str(au.MAX_MEMORY_MB),
                          "--max-connections-per-client", "30",
                          "--handshake-timeout-seconds", "2"],
                         command=[*prlimit(256), ecoutil.IKD]) as ikd:
            self.assertIn(" nofile=256", ikd.stderr())
            pid = ikd.process.pid
            au.probe(ikd.grpc_address)
            baseline_fds = au.open_fds(pid)
            with au.Prober(ikd.grpc_address) as prober:
                # Silent connections: 400 asked, far over the limit.
                silent = open_many(40, ikd.grpc_address)
                time.sleep(1.0)
                per_client = au.metric(ikd, "ik_connections_closed_total",
                                       frontend="grpc",
                                       reason="max_connections_per_client")
                self.assertGreater(per_client, 0)
                self.assertLessEqual(
                    au.metric(ikd, "ik_connections", frontend="grpc"), 96)
                self.assertGreater(
                    au.metric(ikd, "ik_connections_closed_total",
                              frontend="grpc", reason="max_connections"), 0)
                # They never send the preface: closed at the deadline.
                self.assertTrue(au.wait_until(
                    lambda: au.metric(ikd, "ik_connections_closed_total",
                                      frontend="grpc",
                                      reason="handshake_timeout") > 0, 5))
                close_all(silent)
                # Real HTTP/2 connections, handed to gRPC, opened and closed
                # 300 times over.
                for _ in range(10):
                    close_all(open_many(3, ikd.grpc_address, preface=True))
            self.assertEqual(prober.failures, [])
            self.assertLess(prober.worst(), au.PROBE_DEADLINE_SECONDS)
            self.assertTrue(au.wait_until(
                lambda: au.metric(ikd, "ik_connections",
                                  frontend="grpc") == 0, 5),
                "ik_connections{frontend=grpc} did not return to 0")
            self.assertTrue(au.wait_until(
                lambda: au.open_fds(pid) <= baseline_fds + 2, 5),
                f"{au.open_fds(pid)} descriptors open, {baseline_fds} before")
            au.probe(ikd.grpc_address)
            rss = au.rss_mib(pid)
            self.assertLess(rss, au.MAX_MEMORY_MB + au.RSS_ALLOWANCE_MIB)
            print(f"flood: probes {len(prober.times)}, worst "
                  f"{prober.worst() * 1000:.0f} ms; refused per client "
                  f"{per_client:.0f}; RSS {rss:.0f} MiB")

    def test_connections_grpc_closes_are_released(self):
        # gRPC closes idle connections itself (GOAWAY, then close) while the
        # clients keep theirs open: ikd must notice without seeing close().
        with ecoutil.Ikd(["--max-connection-idle-seconds", "1"]) as ikd:
            pid = ikd.process.pid
            baseline_fds = au.open_fds(pid)
            conns = open_many(5, ikd.grpc_address, preface=True)
            self.assertTrue(au.wait_until(
                lambda: au.metric(ikd, "ik_connections",
                                  frontend="grpc") == ATTACKERS * 5, 2))
            self.assertTrue(au.wait_until(
                lambda: au.metric(ikd, "ik_connections",
                                  frontend="grpc") == 0, 5))
            self.assertLessEqual(au.open_fds(pid), baseline_fds + 2)
            close_all(conns)

    def test_out_of_descriptors_ikd_keeps_accepting(self):
        # No connection cap: the descriptors run out, and ikd must come back
        # as soon as they are free again (gRPC 1.51's own listener never did).
        with ecoutil.Ikd(["--max-connections", "0",
                          "--max-connections-per-client", "0"],
                         command=[*prlimit(128), ecoutil.IKD]) as ikd:
            au.probe(ikd.grpc_address)
            conns = open_many(20, ikd.grpc_address)  # 200 > 128
            time.sleep(0.5)
            close_all(conns)  # /metrics needs a descriptor too
            refused = au.wait_until(
                lambda: au.metric(ikd, "ik_connections_closed_total",
                                  frontend="grpc", reason="max_connections"),
                5)
            self.assertGreater(refused, 0, "EMFILE never reached")
            self.assertTrue(au.wait_until(
                lambda: au.metric(ikd, "ik_connections",
                                  frontend="grpc") == 0, 5))
            for _ in range(5):
                self.assertLess(au.probe(ikd.grpc_address),
                                au.PROBE_DEADLINE_SECONDS)
            self.assertIsNone(ikd.process.poll())

    def test_tls_listener_out_of_descriptors_exits_for_a_restart(self):
        # With TLS gRPC owns the listener; once it fails to accept it never
        # accepts again, so ikd reports NOT_SERVING and exits 1.
        certs = ecoutil.temp_dir("ik-attack-certs-")
        ecoutil.run(["bash", ecoutil.source("tests", "make_test_certs.sh"),
                     certs.name], check=True)
        ikd = ecoutil.Ikd(
            ["--tls-cert", os.path.join(certs.name, "server.pem"),
             "--tls-key", os.path.join(certs.name, "server.key"),
             "--grace-period-seconds", "1"],
            command=[*prlimit(64), ecoutil.IKD])
        try:
            conns = open_many(10, ikd.grpc_address)  # 100 > 64
            try:
                ikd.process.wait(15)
            except Exception:  # noqa: BLE001
                pass
            close_all(conns)
            self.assertEqual(ikd.process.poll(), 1, ikd.stderr())
            self.assertIn("Failed accept4", ikd.stderr())
            self.assertIn("stopped accepting", ikd.stderr())
        finally:
            ikd.stop()
            certs.cleanup()

    def test_broken_listening_socket_exits_for_a_restart(self):
        # A listening socket that fails every accept (here shut down through
        # a duplicate of it: accept4 then returns EINVAL) must neither spin
        # nor leave ikd up and deaf: ikd reports NOT_SERVING and exits 1.
        ikd = ecoutil.Ikd(["--grace-period-seconds", "1"])
        try:
            au.probe(ikd.grpc_address)
            port = int(ikd.grpc_address.rsplit(":", 1)[1])
            listening = au.listening_socket_of(ikd.process.pid, port)
            self.assertIsNotNone(listening, "no listening socket found")
            listening.shutdown(socket.SHUT_RDWR)
            listening.close()
            try:
                ikd.process.wait(15)
            except Exception:  # noqa: BLE001
                pass
            self.assertEqual(ikd.process.poll(), 1, ikd.stderr())
            self.assertIn(f"accept on port {port}: Invalid argument",
                          ikd.stderr())
            self.assertIn("stopped accepting", ikd.stderr())
        finally:
            ikd.stop()


if __name__ == "__main__":
    au.main()
