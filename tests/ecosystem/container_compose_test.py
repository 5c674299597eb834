"""docker/compose.yaml's ikd service, three replicas for real (label
container).

`docker-compose up --no-build --scale ikd=3 ikd` from the locally built image
(container_image_test.py builds it; built here when missing), then the
compose file's own `load` service (`ik load --lb round_robin` through the
compose DNS name dns:///ikd:50051) runs a bounded load, and each replica's
/metrics, read from inside the replica, shows it served part of it.
Prometheus and Grafana images cannot be pulled here; their configuration is
checked offline by deploy_config_test.py and dashboard_test.py.
"""

import os
import re
import time
import unittest

import docker_engine
import ecoutil

REPLICAS = 3
LOAD_CALLS = 3000
HEALTHY_TIMEOUT_SECONDS = 90
COMPOSE_FILE = ecoutil.source("docker", "compose.yaml")


class ComposeReplicasTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.engine = docker_engine.Engine().start()
        # A project name of our own, so a user's compose project is left
        # alone.
        cls.project = f"iktest{os.getpid()}"
        try:
            if not docker_engine.image_exists(docker_engine.IMAGE):
                docker_engine.log(f"{docker_engine.IMAGE} missing: building")
                docker_engine.build_image()
            cls.compose("up", "-d", "--no-build", "--scale",
                        f"ikd={REPLICAS}", "ikd", timeout=300)
            cls.replicas = cls.compose("ps", "-q", "ikd").stdout.split()
            start = time.monotonic()
            for replica in cls.replicas:
                docker_engine.wait_healthy(replica, HEALTHY_TIMEOUT_SECONDS)
            docker_engine.log(f"{len(cls.replicas)} replicas healthy in "
                              f"{time.monotonic() - start:.1f} s")
        except BaseException:
            cls.tearDownClass()
            raise

    @classmethod
    def tearDownClass(cls):
        cls.compose("down", "--timeout", "10", "--remove-orphans",
                    check=False, timeout=180)
        cls.engine.stop()

    @classmethod
    def compose(cls, *args, check=True, timeout=120):
        return ecoutil.run(["docker-compose", "-f", COMPOSE_FILE, "-p",
                            cls.project, *args], timeout=timeout, check=check)

    def solves_per_replica(self):
        return [ecoutil.metric_sum(docker_engine.scrape_inside(replica),
                                   "ik_rpc_requests_total", method="solve")
                for replica in self.replicas]

    def test_round_robin_load_reaches_every_replica(self):
        self.assertEqual(len(self.replicas), REPLICAS)
        before = self.solves_per_replica()
        # The compose file's load service, with its --server and --lb, but a
        # bounded unary run instead of its 60 s batch default.
        done = self.compose(
            "--profile", "load", "run", "--rm", "-T", "--no-deps", "load", "load",
            "--server", "dns:///ikd:50051", "--lb", "round_robin",
            "--rpc", "solve", "--concurrency", "3", "--max-calls",
            str(LOAD_CALLS), "--duration", "30s", timeout=120, check=False)
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        calls = re.search(r"^calls:\s+(\d+) \(ok (\d+)\)", done.stdout, re.M)
        self.assertTrue(calls, done.stdout)
        self.assertEqual(int(calls.group(2)), LOAD_CALLS, done.stdout)
        after = self.solves_per_replica()
        served = [a - b for a, b in zip(after, before)]
        docker_engine.log(f"calls per replica: {served}")
        self.assertEqual(sum(served), LOAD_CALLS)
        for count in served:
            # round_robin spreads evenly; every replica well above zero.
            self.assertGreater(count, LOAD_CALLS / REPLICAS / 3, served)


if __name__ == "__main__":
    docker_engine.main()
