"""docker/compose.yaml's ikd service, three replicas for real, behind its
edge proxy (label container).

`docker-compose up --no-build --scale ikd=3 ikd edge` from the locally built
images (container_image_test.py builds ikd's, built here when missing; the
edge image is built here each time, from the layer cache when unchanged),
with the edge's gRPC port published on a free host port (IKD_EDGE_PORT).
Then `ik solve` and a bounded `ik load` from the host go through that port,
the edge finds every replica through Docker's DNS, and each replica's
/metrics, read from inside the replica, shows it served part of the load.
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
# The edge re-resolves `ikd` every few seconds (haproxy.cfg's resolvers).
EDGE_SEES_REPLICAS_TIMEOUT_SECONDS = 30
COMPOSE_FILE = ecoutil.source("docker", "compose.yaml")


class ComposeReplicasTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.engine = docker_engine.Engine().start()
        # A project name and host port of our own, so a user's compose
        # project (and its 127.0.0.1:50051) is left alone.
        cls.project = f"iktest{os.getpid()}"
        cls.edge_address = f"127.0.0.1:{ecoutil.free_port()}"
        try:
            if not docker_engine.image_exists(docker_engine.IMAGE):
                docker_engine.log(f"{docker_engine.IMAGE} missing: building")
                docker_engine.build_image()
            docker_engine.build_edge_image()
            cls.compose("up", "-d", "--no-build", "--scale",
                        f"ikd={REPLICAS}", "ikd", "edge", timeout=300)
            cls.replicas = cls.compose("ps", "-q", "ikd").stdout.split()
            (cls.edge,) = cls.compose("ps", "-q", "edge").stdout.split()
            start = time.monotonic()
            for container in cls.replicas + [cls.edge]:
                docker_engine.wait_healthy(container, HEALTHY_TIMEOUT_SECONDS)
            docker_engine.log(f"{len(cls.replicas)} replicas and the edge "
                              f"healthy in {time.monotonic() - start:.1f} s")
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
        env_port = cls.edge_address.rsplit(":", 1)[1]
        return ecoutil.run(["env", f"IKD_EDGE_PORT={env_port}",
                            "docker-compose", "-f", COMPOSE_FILE, "-p",
                            cls.project, *args], timeout=timeout, check=check)

    def solves_per_replica(self):
        return [ecoutil.metric_sum(docker_engine.scrape_inside(replica),
                                   "ik_rpc_requests_total", method="solve")
                for replica in self.replicas]

    def edge_servers_up(self):
        samples = docker_engine.scrape_inside(self.edge, port=8404)
        return ecoutil.metric_sum(samples, "haproxy_backend_active_servers",
                                  proxy="ikd")

    def test_edge_runs_as_its_image_user(self):
        user = docker_engine.docker("inspect", "--format",
                                    "{{.Config.User}}", self.edge)
        self.assertEqual(user.stdout.strip(), "10002:10002")

    def test_load_through_the_edge_reaches_every_replica(self):
        self.assertEqual(len(self.replicas), REPLICAS)
        self.assertTrue(ecoutil.wait_until(
            lambda: self.edge_servers_up() == REPLICAS,
            EDGE_SEES_REPLICAS_TIMEOUT_SECONDS),
            f"the edge sees {self.edge_servers_up():.0f} replicas")
        done = ecoutil.run([ecoutil.IK, "solve", "--server",
                            self.edge_address, "--upper", "104", "--lower",
                            "185", "--target", "150,160"], timeout=30)
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        before = self.solves_per_replica()
        # One client, one connection to the edge: the edge spreads its
        # calls over the replicas.
        done = ecoutil.run([ecoutil.IK, "load", "--server", self.edge_address,
                            "--rpc", "solve", "--concurrency", "3",
                            "--max-calls", str(LOAD_CALLS), "--duration",
                            "30s"], timeout=120)
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        calls = re.search(r"^calls:\s+(\d+) \(ok (\d+)\)", done.stdout, re.M)
        self.assertTrue(calls, done.stdout)
        self.assertEqual(int(calls.group(2)), LOAD_CALLS, done.stdout)
        after = self.solves_per_replica()
        served = [a - b for a, b in zip(after, before)]
        docker_engine.log(f"calls per replica through the edge: {served}")
        self.assertEqual(sum(served), LOAD_CALLS)
        for count in served:
            # The edge's roundrobin spreads evenly; every replica well above
            # zero.
            self.assertGreater(count, LOAD_CALLS / REPLICAS / 3, served)


if __name__ == "__main__":
    docker_engine.main()
