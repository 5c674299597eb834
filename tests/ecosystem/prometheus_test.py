#!/usr/bin/python3
"""A real Prometheus (Debian's /usr/bin/prometheus) scrapes a live ikd every
second; after Solve, SolveBatch and SolveStream traffic its HTTP API shows
exactly the counts ikd's own /metrics has, the p99 latency from the histogram
is a finite number, and every query of the Grafana dashboard evaluates.
"""

import json
import math
import os
import signal
import subprocess
import sys
import time
import unittest
import urllib.parse

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dashboard_util  # noqa: E402
import ecoutil  # noqa: E402

PROMETHEUS = "/usr/bin/prometheus"
WAIT_SECONDS = 30  # for the first scrape, and again for the traffic
P99 = ("histogram_quantile(0.99, sum by (le) "
       "(rate(ik_rpc_duration_seconds_bucket[1m])))")


class Prometheus:
    """Prometheus on 127.0.0.1:<free port> with a temporary storage dir."""

    def __init__(self, workdir, metrics_address):
        config = os.path.join(workdir, "prometheus.yml")
        with open(config, "w", encoding="utf-8") as f:
            # job "ikd", as docker/prometheus.yml, so the dashboard's
            # job="ikd" selectors match.
            f.write("global:\n  scrape_interval: 1s\n"
                    "  evaluation_interval: 1s\n"
                    "scrape_configs:\n  - job_name: ikd\n"
                    "    static_configs:\n"
                    f"      - targets: ['{metrics_address}']\n")
        self.log = open(os.path.join(workdir, "prometheus.log"), "w+")
        for attempt in range(3):  # the free port may be taken meanwhile
            self.address = f"127.0.0.1:{ecoutil.free_port()}"
            self.process = subprocess.Popen(
                [PROMETHEUS, "--config.file=" + config,
                 "--storage.tsdb.path=" + os.path.join(workdir, f"data{attempt}"),
                 "--web.listen-address=" + self.address,
                 "--log.level=warn"],
                stdin=subprocess.DEVNULL, stdout=self.log, stderr=self.log)
            if ecoutil.wait_until(self._ready, 20):
                return
            self.stop()
        raise AssertionError("Prometheus did not become ready:\n" +
                             self.log_text())

    def _ready(self):
        if self.process.poll() is not None:
            return True  # exited: stop waiting (checked below)
        status, _ = ecoutil.http_get(self.address, "/-/ready", timeout=2)
        return status == 200

    def ready(self):
        return self.process.poll() is None

    def query(self, promql):
        """The API's `data` of an instant query; raises on an error status."""
        path = "/api/v1/query?" + urllib.parse.urlencode({"query": promql})
        status, body = ecoutil.http_get(self.address, path)
        if status != 200:
            raise AssertionError(f"query {promql!r}: HTTP {status} {body}")
        answer = json.loads(body)
        if answer.get("status") != "success":
            raise AssertionError(f"query {promql!r}: {answer}")
        return answer["data"]

    def vector(self, promql):
        """{frozenset(labels): float} of an instant vector query."""
        return {frozenset(r["metric"].items()): float(r["value"][1])
                for r in self.query(promql)["result"]}

    def log_text(self):
        self.log.flush()
        self.log.seek(0)
        return self.log.read()[-4000:]

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(5)


class RealPrometheusTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not os.access(PROMETHEUS, os.X_OK):
            raise unittest.SkipTest(
                "/usr/bin/prometheus missing: install the Debian package "
                "prometheus (scripts/setup.sh)")
        cls.tmp = ecoutil.temp_dir("ik-prometheus-")
        cls.ikd = ecoutil.Ikd(["--verify-sample", "1"])
        try:
            cls.prometheus = Prometheus(cls.tmp.name, cls.ikd.metrics_address)
        except BaseException:
            cls.ikd.stop()
            cls.tmp.cleanup()
            raise

    @classmethod
    def tearDownClass(cls):
        cls.prometheus.stop()
        cls.ikd.stop()
        cls.tmp.cleanup()

    def ik(self, *args, input_text=None):
        return ecoutil.run([ecoutil.IK, *args, "--server",
                            self.ikd.grpc_address], input_text=input_text,
                           timeout=60, check=True)

    def test_scrapes_traffic_and_answers_queries(self):
        prometheus = self.prometheus
        start = time.monotonic()
        # Traffic must come after the first scrape, so rate() over [1m] sees
        # the counters move (a single sample has no rate).
        up = ecoutil.wait_until(
            lambda: prometheus.vector('up{job="ikd"}'), WAIT_SECONDS)
        self.assertEqual(list(up.values()), [1.0],
                         "no successful scrape of ikd:\n" +
                         prometheus.log_text())
        print(f"first scrape after {time.monotonic() - start:.1f} s")

        self.ik("solve", "--upper", "104", "--lower", "185",
                "--target", "150,160")
        self.ik("batch", "--upper", "1", "--lower", "1", "--in", "-",
                "--out", "-", input_text="x,y\n1,1\n5,0\n0,0\n0.5,0\n")
        self.ik("load", "--rpc", "solve", "--concurrency", "2",
                "--duration", "1500ms")
        self.ik("load", "--rpc", "batch", "--batch-size", "100",
                "--max-calls", "30")
        self.ik("load", "--rpc", "stream", "--max-calls", "20")
        # Traffic over: ikd's own counters are what Prometheus must reach.
        direct = self.ikd.scrape()
        expected = {}
        for method in ("solve", "solve_batch", "solve_stream"):
            expected[method] = ecoutil.metric_sum(
                direct, "ik_rpc_requests_total", method=method, code="ok")
            self.assertGreater(expected[method], 0, method)
        solves = ecoutil.metric_sum(direct, "ik_solves_total")
        self.assertGreaterEqual(solves, 1 + 4 + 30 * 100 + 20)

        def caught_up():
            by_method = prometheus.vector(
                'sum by (method) (ik_rpc_requests_total{code="ok"})')
            # Methods without traffic (solve3*, the HTTP gateway's) are 0.
            seen = {dict(k)["method"]: v for k, v in by_method.items()
                    if v > 0}
            total = prometheus.vector("sum(ik_solves_total)")
            return (seen == expected and
                    list(total.values()) == [solves]) and (seen, total)

        self.assertTrue(ecoutil.wait_until(caught_up, WAIT_SECONDS),
                        f"Prometheus never showed the traffic {expected}, "
                        f"{solves} solves; last: "
                        f"{prometheus.vector('ik_rpc_requests_total')}")
        print(f"traffic visible after {time.monotonic() - start:.1f} s")

        p99 = prometheus.vector(P99)
        self.assertEqual(len(p99), 1, p99)
        (value,) = p99.values()
        self.assertTrue(math.isfinite(value), f"{P99} = {value}")
        # Between the first bucket bound and the last (10 us .. 1 s).
        self.assertGreater(value, 0)
        self.assertLessEqual(value, 1.0)

        if "--verify-sample" in ecoutil.ikd_flags():
            # ikd runs with --verify-sample 1: the shadow verifier's counts
            # reach Prometheus too, and no answer failed.
            passed = ecoutil.wait_until(lambda: prometheus.vector(
                'sum(ik_verifications_total{result="pass"}) > 0'),
                WAIT_SECONDS)
            self.assertTrue(passed, "no verification reached Prometheus")
            self.assertEqual(list(prometheus.vector(
                'sum(ik_verifications_total{result="fail"})').values()),
                [0.0])

        # Every dashboard query is valid PromQL on this Prometheus, and the
        # traffic panels have data.
        dashboard = dashboard_util.load(ecoutil.source(
            "docker", "grafana", "dashboards", "ikd.json"))
        empty = []
        for title, expr in dashboard_util.expressions(dashboard):
            data = prometheus.query(dashboard_util.plain_promql(expr))
            if not data["result"]:
                empty.append(title)
        print("dashboard panels without data now:", sorted(set(empty)))
        for title in ("Request rate by method", "Latency quantiles (all "
                      "methods)", "Outcomes", "Batch sizes",
                      "Requests per replica"):
            self.assertNotIn(title, empty)


if __name__ == "__main__":
    ecoutil.main()
