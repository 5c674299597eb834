#!/usr/bin/python3
"""docker/grafana/dashboards/ikd.json parses, shows what an operator needs,
and queries only metrics, labels and label values a real ikd exports: every
name is checked against a /metrics scrape of a live ikd after real calls.
"""

import json
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dashboard_util  # noqa: E402
import ecoutil  # noqa: E402

yaml = ecoutil.require_module("yaml", "python3-yaml")

DASHBOARD = ecoutil.source("docker", "grafana", "dashboards", "ikd.json")
DATASOURCES = ecoutil.source("docker", "grafana", "provisioning",
                             "datasources", "prometheus.yml")


class DashboardStructureTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dashboard = dashboard_util.load(DASHBOARD)
        cls.exprs = dashboard_util.expressions(cls.dashboard)
        cls.text = "\n".join(e for _, e in cls.exprs)

    def test_panels_are_well_formed(self):
        with open(DATASOURCES, encoding="utf-8") as f:
            uids = {d["uid"] for d in yaml.safe_load(f)["datasources"]}
        ids = []
        for panel in dashboard_util.panels(self.dashboard):
            ids.append(panel["id"])
            self.assertIn("gridPos", panel, panel.get("title"))
            if panel["type"] == "row":
                continue
            self.assertTrue(panel.get("title"))
            self.assertIn(panel["datasource"]["uid"], uids, panel["title"])
            self.assertTrue(panel["targets"], panel["title"])
            refs = [t["refId"] for t in panel["targets"]]
            self.assertEqual(len(refs), len(set(refs)), panel["title"])
        self.assertEqual(len(ids), len(set(ids)), "panel ids must be unique")
        self.assertEqual(self.dashboard["uid"], "ikd")

    def test_shows_what_the_issue_asks_for(self):
        text = self.text
        # Request rate, and errors by code.
        self.assertRegex(text, r"sum by \(method\) \(rate\(ik_rpc_requests_total")
        self.assertRegex(text, r"by \(method, code\) \(rate\(ik_rpc_requests_"
                               r'total\{[^}]*code!="ok"')
        # Latency quantiles from the histogram buckets.
        for q in ("0.5", "0.9", "0.99"):
            self.assertIn(f"histogram_quantile({q}, sum by (le) (rate("
                          "ik_rpc_duration_seconds_bucket", text)
        self.assertIn("ik_solves_total", text)           # outcomes
        self.assertIn("ik_batch_targets_bucket", text)   # batch sizes
        self.assertRegex(text, r'ik_verifications_total\{[^}]*result="fail"')
        self.assertIn("ik_verification_dropped_total", text)

    def test_every_query_names_a_metric(self):
        self.assertGreaterEqual(len(self.exprs), 10)
        for title, expr in self.exprs:
            selectors, _ = dashboard_util.parse(expr)
            self.assertTrue(selectors, f"{title}: {expr}")

    def test_replica_variable(self):
        (variable,) = self.dashboard["templating"]["list"]
        self.assertEqual(variable["name"], "instance")
        for title, expr in self.exprs:
            self.assertIn('instance=~"$instance"', expr, title)


class DashboardMetricsTest(unittest.TestCase):
    """Names against a real scrape."""

    @classmethod
    def setUpClass(cls):
        cls.ikd = ecoutil.Ikd(["--verify-sample", "1"])
        try:
            server = ["--server", cls.ikd.grpc_address]
            ecoutil.run([ecoutil.IK, "solve", "--upper", "104", "--lower",
                         "185", "--target", "150,160", *server], check=True)
            ecoutil.run([ecoutil.IK, "batch", "--upper", "1", "--lower", "1",
                         "--in", "-", "--out", "-", *server],
                        input_text="x,y\n1,1\n5,0\n0,0\n", check=True)
            ecoutil.run([ecoutil.IK, "load", "--rpc", "stream",
                         "--max-calls", "5", *server], check=True)
            bad = ecoutil.run([ecoutil.IK, "solve", "--upper", "-1",
                               "--lower", "1", "--target", "1,1", *server])
            assert bad.returncode == 1, bad.stderr
            cls.samples = cls.ikd.scrape()
        except BaseException:
            cls.ikd.stop()
            raise

    @classmethod
    def tearDownClass(cls):
        cls.ikd.stop()

    def test_the_calls_were_counted(self):
        self.assertGreaterEqual(ecoutil.metric_sum(
            self.samples, "ik_rpc_requests_total", method="solve_stream",
            code="ok"), 1)  # one stream, five round trips
        self.assertEqual(ecoutil.metric_sum(
            self.samples, "ik_solves_total"), 1 + 3 + 5)
        self.assertEqual(ecoutil.metric_sum(
            self.samples, "ik_rpc_requests_total", method="solve",
            code="invalid_argument"), 1)

    def test_every_queried_name_is_exported(self):
        problems = dashboard_util.problems(
            dashboard_util.expressions(dashboard_util.load(DASHBOARD)),
            self.samples)
        self.assertEqual(problems, [], "\n".join(problems))

    def test_verification_metrics_when_ikd_verifies(self):
        names = {n for n, _, _ in self.samples}
        self.assertIn("ik_verifications_total", names)
        self.assertIn("ik_verification_dropped_total", names)

    def test_the_check_can_fail(self):
        bad = [("bogus", 'sum(rate(ik_bogus_total{job="ikd"}[1m]))'),
               ("label", 'sum by (colour) (ik_solves_total)'),
               ("value", 'ik_solves_total{outcome="missed"}'),
               ("matcher", 'ik_rpc_in_flight{shape="round"}')]
        problems = dashboard_util.problems(bad, self.samples)
        for title, _ in bad:
            self.assertTrue([p for p in problems if p.startswith(title + ":")],
                            f"{title} not reported: {problems}")


if __name__ == "__main__":
    ecoutil.main()
