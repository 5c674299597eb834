#!/usr/bin/python3
"""Scaling out: `ik --server A,B,C --lb round_robin` spreads a bounded load
over three live ikd, keeps going when one is killed mid-run (only calls in
flight on it fail), and a fresh client with the dead address still in its
list succeeds on every call. Without --lb (pick_first) one server gets all.
"""

import os
import re
import signal
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ecoutil  # noqa: E402

CONCURRENCY = 2
# Calls in flight on the killed server (at most CONCURRENCY), plus picks
# racing the connection's failure; anything above means calls kept going to
# the dead server.
MAX_ERRORS = 2 * CONCURRENCY


def ok_solves(ikd):
    return ecoutil.metric_sum(ikd.scrape(), "ik_rpc_requests_total",
                              method="solve", code="ok")


def report_field(text, name):
    match = re.search(rf"^{name}:\s+(\d+)", text, re.M)
    if not match:
        raise AssertionError(f"no {name} in ik load output:\n{text}")
    return int(match.group(1))


def start_three():
    servers = []
    try:
        for _ in range(3):
            servers.append(ecoutil.Ikd())
    except BaseException:
        ecoutil.stop_all(servers)
        raise
    return servers, ",".join(s.grpc_address for s in servers)


def load_argv(target, *args, lb=True):
    argv = [ecoutil.IK, "load", "--rpc", "solve", "--server", target,
            "--timeout-seconds", "5", *args]
    if lb:
        argv += ["--lb", "round_robin"]
    return argv


class ServerListTest(unittest.TestCase):
    """Three servers that stay up."""

    @classmethod
    def setUpClass(cls):
        cls.servers, cls.target = start_three()

    @classmethod
    def tearDownClass(cls):
        ecoutil.stop_all(cls.servers)

    def test_pick_first_uses_one_server(self):
        before = [ok_solves(s) for s in self.servers]
        ecoutil.run(load_argv(self.target, "--max-calls", "60", lb=False),
                    check=True)
        moved = [ok_solves(s) - b for s, b in zip(self.servers, before)]
        self.assertEqual(sorted(moved), [0, 0, 60], moved)

    def test_round_robin_spreads_evenly(self):
        before = [ok_solves(s) for s in self.servers]
        ecoutil.run(load_argv(self.target, "--max-calls", "300"), check=True)
        moved = [ok_solves(s) - b for s, b in zip(self.servers, before)]
        self.assertEqual(sum(moved), 300, moved)
        # One channel, every ready address in turn: 100 each, give or take
        # the calls sent while the connections came up.
        for count in moved:
            self.assertGreater(count, 60, moved)

    def test_health_through_a_list(self):
        done = ecoutil.run([ecoutil.IK, "health", "--server", self.target,
                            "--lb", "round_robin"], timeout=30)
        self.assertEqual((done.returncode, done.stdout), (0, "SERVING\n"))

    def test_dns_target(self):
        # dns:/// resolves the name to its addresses (localhost: 127.0.0.1,
        # perhaps ::1 where nothing listens, which round_robin skips).
        port = self.servers[0].grpc_address.rsplit(":", 1)[1]
        done = ecoutil.run([ecoutil.IK, "health", "--server",
                            f"dns:///localhost:{port}", "--lb", "round_robin"],
                           timeout=30)
        self.assertEqual((done.returncode, done.stdout), (0, "SERVING\n"),
                         done.stderr)

    def test_ipv6_lists_parse(self):
        # Accepted (nothing listens there: unreachable, exit 1, not usage 2).
        done = ecoutil.run([ecoutil.IK, "health", "--timeout-seconds", "1",
                            "--server", "[::1]:1,[::1]:2"], timeout=30)
        self.assertEqual(done.returncode, 1, done.stderr)

    def test_bad_server_lists_are_usage_errors(self):
        for server in ("127.0.0.1:1,localhost:2", "127.0.0.1:1,",
                       "[::1]:1,127.0.0.1:2", "127.0.0.1:1,127.0.0.1:99999"):
            done = ecoutil.run([ecoutil.IK, "health", "--server", server])
            self.assertEqual(done.returncode, 2, server)
            self.assertIn("--server: a list of servers", done.stderr)
        done = ecoutil.run([ecoutil.IK, "health", "--lb", "random"])
        self.assertEqual(done.returncode, 2)
        self.assertIn("--lb: expected pick_first or round_robin", done.stderr)


class RoundRobinKillTest(unittest.TestCase):
    def setUp(self):
        self.servers, self.target = start_three()
        self.addCleanup(ecoutil.stop_all, self.servers)

    def load(self, *args):
        return load_argv(self.target, *args)

    def test_round_robin_spreads_and_survives_a_kill(self):
        before = [ok_solves(s) for s in self.servers]
        self.assertEqual(before, [0, 0, 0])
        run = subprocess.Popen(
            self.load("--concurrency", str(CONCURRENCY), "--duration", "3s"),
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            # Mid-run, once every server has answered some calls, one dies
            # abruptly (SIGKILL: no drain, connections reset).
            started = time.monotonic()
            ecoutil.wait_until(
                lambda: min(ok_solves(s) for s in self.servers) > 100, 2.5,
                interval=0.05)
            killed_after = time.monotonic() - started
            at_kill = [ok_solves(s) for s in self.servers]
            victim = self.servers[1]
            victim.stop(signal.SIGKILL)
            survivors = [self.servers[0], self.servers[2]]
            after_kill = [ok_solves(s) for s in survivors]
            out, err = run.communicate(timeout=30)
        finally:
            if run.poll() is None:
                run.kill()
                run.wait(5)
        print(out)
        print(f"killed server 1 after {killed_after:.2f} s of 3 s: {at_kill}")
        self.assertLess(killed_after, 2.5, "the load never reached every "
                        f"server: {at_kill}")
        for i, count in enumerate(at_kill):
            self.assertGreater(count, 10, f"server {i} got no share: {at_kill}")
        # Round robin: near-even shares (each within 2x of the others).
        self.assertLess(max(at_kill), 2 * min(at_kill) + 20, at_kill)

        errors = report_field(out, "errors")
        calls = report_field(out, "calls")
        self.assertLessEqual(errors, MAX_ERRORS, out + err)
        if errors:
            self.assertRegex(out, r"errors:\s+\d+ \((UNAVAILABLE|CANCELLED)=")
            self.assertEqual(run.returncode, 1)
        self.assertGreater(calls - errors, sum(at_kill))
        # After the kill the two live servers took the rest of the run.
        final = [ok_solves(s) for s in survivors]
        for i, (a, b) in enumerate(zip(after_kill, final)):
            self.assertGreater(b - a, 50, f"survivor {i}: {a} -> {b}")

        # A fresh client whose list still names the dead server: every call
        # succeeds, on the live two.
        fresh = ecoutil.run(self.load("--max-calls", "200",
                                      "--concurrency", "2"), timeout=60)
        self.assertEqual(fresh.returncode, 0, fresh.stdout + fresh.stderr)
        self.assertEqual(report_field(fresh.stdout, "errors"), 0)
        moved = [ok_solves(s) - f for s, f in zip(survivors, final)]
        self.assertEqual(sum(moved), 200, moved)
        self.assertTrue(all(m >= 50 for m in moved), moved)


if __name__ == "__main__":
    ecoutil.main()
