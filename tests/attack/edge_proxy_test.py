#!/usr/bin/python3
"""The edge proxy (docker/edge/haproxy.cfg, HAProxy) in front of ikd: gRPC
works through it, and HTTP/2 rapid reset (CVE-2023-44487) sent through it
leaves ikd bounded and answering.

ikd (ecoutil.Ikd) and HAProxy run as real processes on loopback: HAProxy
reads the committed configuration unchanged, its addresses from the
environment (EDGE_*). Normal traffic through the proxy: unary Solve, an
error with its status and message (trailers), SolveBatch, a SolveStream,
health and reflection (the `ik` client and Python stubs). The attack is
attackutil.rapid_reset, unpaced, from 127.0.0.2 and up; the probe connects
to the proxy from 127.0.0.1. Asserted: the probe gets a normal Solve within
1 s during and after, ikd's RSS stays within --max-memory-mb 128 plus 64
MiB, HAProxy's within PROXY_RSS_BOUND_MIB, and most reset streams never
reach ikd.
"""

import os
import shutil
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import attackutil as au  # noqa: E402
from attackutil import ecoutil  # noqa: E402

CONFIG = ecoutil.source("docker", "edge", "haproxy.cfg")
# Seconds the attack lasts.
ATTACK_SECONDS = float(os.environ.get("IK_ATTACK_SECONDS", "10"))
# Attacking processes and connections each: one unpaced process leaves a
# core of a two-core test machine to ikd, HAProxy and the probe, so the
# probe measures the proxy rather than CPU starvation. The two-process runs
# (minutes, in docs/reliability.md) are too CPU-bound for a suite test.
ATTACK_PROCESSES = 1
ATTACK_CONNECTIONS_EACH = 4
# Share of the reset streams that may reach ikd as calls: HAProxy answers
# most resets itself (measured 5-17 %); without it every one is a call.
MAX_SHARE_REACHING_IKD = 0.5
# The attacker's CPU priority (nice): a real attacker runs on other
# machines, this one shares two cores with ikd, HAProxy, the probe and
# whatever else the machine runs; at equal priority a loaded machine made
# the probe measure scheduling (one probe in ~100 over 1 s at load 16).
ATTACKER_NICENESS = 10
# HAProxy's RSS bound under the attack, MiB: measured 21-32 MiB with six
# connections (docs/reliability.md); 64 leaves room for allocator noise but
# fails on growth per reset stream.
PROXY_RSS_BOUND_MIB = 64
STARTUP_TIMEOUT_SECONDS = 10


class EdgeProxy:
    """HAProxy with docker/edge/haproxy.cfg in front of `ikd_address`, on
    free loopback ports; one process (-db: foreground, no master)."""

    def __init__(self, ikd_address):
        self.grpc_address = f"127.0.0.1:{ecoutil.free_port()}"
        self.health_address = f"127.0.0.1:{ecoutil.free_port()}"
        env = {**os.environ,
               "EDGE_GRPC_LISTEN": self.grpc_address,
               "EDGE_HEALTH_LISTEN": self.health_address,
               "EDGE_IKD_ADDRESS": ikd_address,
               "EDGE_IKD_SERVERS": "1"}
        self.log = ecoutil.temp_dir("ik-edge-")
        self._stderr = open(os.path.join(self.log.name, "haproxy.log"), "w+")
        self.process = subprocess.Popen(
            ["haproxy", "-db", "-f", CONFIG], env=env,
            stdin=subprocess.DEVNULL, stdout=self._stderr,
            stderr=subprocess.STDOUT)
        if not ecoutil.wait_until(self._healthy, STARTUP_TIMEOUT_SECONDS):
            self.stop()
            raise AssertionError("HAProxy did not report ikd up:\n" +
                                 self.output())

    def _healthy(self):
        if self.process.poll() is not None:
            raise AssertionError(f"HAProxy exited {self.process.returncode}"
                                 f":\n{self.output()}")
        return ecoutil.http_get(self.health_address, "/healthz")[0] == 200

    def scrape(self):
        """HAProxy's own metrics (haproxy_*), from the health port."""
        status, body = ecoutil.http_get(self.health_address, "/metrics")
        if status != 200:
            raise AssertionError(f"GET {self.health_address}/metrics: "
                                 f"status {status}")
        return ecoutil.parse_metrics(body)

    def output(self):
        self._stderr.flush()
        self._stderr.seek(0)
        return self._stderr.read()[-4000:]

    def stop(self):
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(5)
        self._stderr.close()
        self.log.cleanup()


class EdgeProxyTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if shutil.which("haproxy") is None:
            if ecoutil.in_ci():
                raise AssertionError("haproxy missing (CI=true)")
            raise unittest.SkipTest("haproxy missing: install the Debian "
                                    "package haproxy (scripts/setup.sh test)")
        cls.stubs = ecoutil.temp_dir("ik-edge-stubs-")
        ecoutil.generate_reflection_stubs(cls.stubs.name)
        cls.ikd = ecoutil.Ikd(["--max-memory-mb", str(au.MAX_MEMORY_MB),
                               "--max-batch", "10000", "--threads", "1"])
        try:
            cls.proxy = EdgeProxy(cls.ikd.grpc_address)
        except BaseException:
            cls.ikd.stop()
            cls.stubs.cleanup()
            raise

    @classmethod
    def tearDownClass(cls):
        cls.proxy.stop()
        cls.ikd.stop()
        cls.stubs.cleanup()

    def ik(self, *args):
        return ecoutil.run([ecoutil.IK, *args, "--server",
                            self.proxy.grpc_address, "--timeout-seconds", "5"],
                           timeout=30)

    def channel(self):
        return au.grpc.insecure_channel(self.proxy.grpc_address)

    def test_unary_solve_and_errors_pass_through(self):
        self.assertLess(au.probe(self.proxy.grpc_address),
                        au.PROBE_DEADLINE_SECONDS)
        done = self.ik("solve", "--upper", "104", "--lower", "185",
                       "--target", "150,160")
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        # A trailers-only answer: ikd's status and message reach the client.
        request = au.solve_request()
        request.limb.upper_length = -1
        with self.channel() as channel:
            with self.assertRaises(au.grpc.RpcError) as caught:
                au.ik_pb2_grpc.IkServiceStub(channel).Solve(request,
                                                            timeout=5)
        self.assertEqual(caught.exception.code(),
                         au.grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("upper_length", caught.exception.details())

    def test_batch_and_stream_pass_through(self):
        with self.channel() as channel:
            stub = au.ik_pb2_grpc.IkServiceStub(channel)
            batch = au.ik_pb2.SolveBatchRequest()
            batch.limb.CopyFrom(au.solve_request().limb)
            batch.target_x.extend(100 + i % 50 for i in range(1000))
            batch.target_y.extend([150] * 1000)
            answer = stub.SolveBatch(batch, timeout=5)
            self.assertEqual(len(answer.outcome), 1000)
            self.assertTrue(all(o == au.ik_pb2.REACHED
                                for o in answer.outcome))
            answers = list(stub.SolveStream(
                iter([au.solve_request()] * 50), timeout=5))
            self.assertEqual(len(answers), 50)
            self.assertTrue(all(a.outcome == au.ik_pb2.REACHED
                                for a in answers))

    def test_health_and_reflection_pass_through(self):
        done = self.ik("health")
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        self.assertIn("SERVING", done.stdout)
        # Reflection (a bidirectional stream of gRPC's own service).
        from ik_test_reflection import reflection_pb2, reflection_pb2_grpc
        with self.channel() as channel:
            stub = reflection_pb2_grpc.ServerReflectionStub(channel)
            (answer,) = list(stub.ServerReflectionInfo(
                iter([reflection_pb2.ServerReflectionRequest(
                    list_services="")]), timeout=5))
        names = {s.name for s in answer.list_services_response.service}
        self.assertIn("ik.v1.IkService", names)

    def test_rapid_reset_through_the_proxy_leaves_ikd_answering(self):
        ikd_pid = self.ikd.process.pid
        addresses = [[au.attacker_address(p * ATTACK_CONNECTIONS_EACH + c)
                      for c in range(ATTACK_CONNECTIONS_EACH)]
                     for p in range(ATTACK_PROCESSES)]
        cancelled_before = au.metric(self.ikd, "ik_rpc_requests_total",
                                     method="solve", code="cancelled")
        with au.RssSampler(ikd_pid) as ikd_rss, \
                au.RssSampler(self.proxy.process.pid) as proxy_rss, \
                au.Prober(self.proxy.grpc_address, fresh=False) as prober:
            results = au.run_attackers(
                au.rapid_reset,
                [(a, self.proxy.grpc_address, ATTACK_SECONDS)
                 for a in addresses], niceness=ATTACKER_NICENESS)
            time.sleep(1.0)  # and after
        sent = sum(r[0] for r in results)
        cancelled = au.metric(self.ikd, "ik_rpc_requests_total",
                              method="solve",
                              code="cancelled") - cancelled_before
        edge = self.proxy.scrape()
        to_ikd = ecoutil.metric_sum(
            edge, "haproxy_backend_connection_attempts_total", proxy="ikd")
        connect_ms = 1000 * ecoutil.metric_sum(
            edge, "haproxy_backend_max_connect_time_seconds", proxy="ikd")
        queued = ecoutil.metric_sum(edge, "haproxy_backend_max_queue",
                                    proxy="ikd")
        in_flight = ecoutil.metric_sum(edge, "haproxy_backend_max_sessions",
                                       proxy="ikd")
        times = sorted(prober.times) or [float("nan")]
        print(f"rapid reset through HAProxy: {sent} streams reset in "
              f"{ATTACK_SECONDS:g} s ({sent / ATTACK_SECONDS:.0f}/s) over "
              f"{sum(r[1] for r in results)} connections; {cancelled:.0f} "
              f"reached ikd as cancelled calls over {to_ikd:.0f} HAProxy "
              f"connections to ikd (slowest connect {connect_ms:.0f} ms, at "
              f"most {in_flight:.0f} calls in flight, {queued:.0f} queued); "
              f"peak RSS ikd "
              f"{ikd_rss.peak:.0f} MiB, HAProxy {proxy_rss.peak:.0f} MiB; "
              f"probe {len(prober.times)} ok, {len(prober.failures)} failed, "
              f"p50 {times[len(times) // 2] * 1000:.0f} ms, worst "
              f"{times[-1] * 1000:.0f} ms")
        print(f"  ikd RSS (MiB) over time: {ikd_rss.summary()}")
        print(f"  HAProxy RSS (MiB) over time: {proxy_rss.summary()}")
        self.assertGreater(sent, 10_000, "the attack hardly ran")
        self.assertLess(cancelled, sent * MAX_SHARE_REACHING_IKD)
        self.assertEqual(prober.failures, [])
        self.assertLess(prober.worst(), au.PROBE_DEADLINE_SECONDS)
        self.assertLess(ikd_rss.peak, au.MAX_MEMORY_MB + au.RSS_ALLOWANCE_MIB)
        self.assertLess(proxy_rss.peak, PROXY_RSS_BOUND_MIB)
        # After: answered within the bound on a new connection, and the
        # proxy still reports ikd up.
        self.assertTrue(au.wait_until(
            lambda: au.probe(self.proxy.grpc_address) <
            au.PROBE_DEADLINE_SECONDS, 5))
        self.assertEqual(
            ecoutil.http_get(self.proxy.health_address, "/healthz")[0], 200)


if __name__ == "__main__":
    au.main()
