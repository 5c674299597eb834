#!/usr/bin/python3
"""The deployment files are valid and agree with each other and with the
binaries: docker/prometheus.yml passes `promtool check config`;
docker/compose.yaml passes `docker-compose config` and scales (no fixed
ikd host port), its Prometheus discovers every replica and its Grafana is
provisioned with the dashboard, and gRPC from the host reaches ikd only
through the edge proxy (docker/edge); docker/k8s/*.yaml are well-formed
manifests (headless Service, the edge as a sidecar in front of ikd's
loopback-only gRPC port, gRPC health readiness, round_robin client). Every
ikd or ik flag these files pass is one the built binary accepts.
"""

import glob
import json
import os
import re
import shutil
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ecoutil  # noqa: E402

yaml = ecoutil.require_module("yaml", "python3-yaml")

DOCKER = ecoutil.source("docker")
PROMTOOL = "/usr/bin/promtool"


def load_yaml(path):
    with open(path, encoding="utf-8") as f:
        return yaml.safe_load(f)


def flags_of(argv):
    return [a.split("=")[0] for a in argv if a.startswith("--")]


def host_port(port):
    """(host_ip, published) of a compose port, long or short syntax."""
    if isinstance(port, dict):
        return port.get("host_ip", ""), str(port.get("published", ""))
    parts = str(port).split("/")[0].rsplit(":", 2)
    if len(parts) == 1:
        return "", ""  # container port only: Docker picks a host port
    if len(parts) == 2:
        return "", parts[0]
    return parts[0], parts[1]


def dockerfile_entrypoint():
    with open(os.path.join(DOCKER, "Dockerfile"), encoding="utf-8") as f:
        (line,) = [l for l in f if l.startswith("ENTRYPOINT")]
    return json.loads(line.partition(" ")[2])


def flag_value(argv, flag):
    return argv[argv.index(flag) + 1]


# The Dockerfile of each image the deployment files run.
IMAGE_DOCKERFILES = {"ikd:latest": os.path.join(DOCKER, "Dockerfile"),
                     "ikd-edge:latest": os.path.join(DOCKER, "edge",
                                                     "Dockerfile")}


def image_uid(image):
    """The numeric USER of `image`'s Dockerfile."""
    with open(IMAGE_DOCKERFILES[image], encoding="utf-8") as f:
        (uid,) = re.findall(r"^USER (\d+)", f.read(), re.M)
    return uid


class PrometheusConfigTest(unittest.TestCase):
    def test_promtool_check_config(self):
        if not os.access(PROMTOOL, os.X_OK):
            self.skipTest("promtool missing: install the Debian package "
                          "prometheus (scripts/setup.sh)")
        done = ecoutil.run([PROMTOOL, "check", "config",
                            os.path.join(DOCKER, "prometheus.yml")])
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        self.assertIn("SUCCESS", done.stdout + done.stderr)

    def test_promtool_rejects_a_broken_config(self):
        if not os.access(PROMTOOL, os.X_OK):
            self.skipTest("promtool missing")
        with ecoutil.temp_dir("ik-promtool-") as tmp:
            bad = os.path.join(tmp, "bad.yml")
            with open(bad, "w") as f:
                f.write("scrape_configs:\n  - job_name: ikd\n"
                        "    dns_sd_configs:\n      - names: [ikd]\n"
                        "        type: AAAAA\n")
            self.assertNotEqual(ecoutil.run([PROMTOOL, "check", "config",
                                             bad]).returncode, 0)

    def test_discovers_every_ikd_replica(self):
        config = load_yaml(os.path.join(DOCKER, "prometheus.yml"))
        (job,) = [j for j in config["scrape_configs"]
                  if j["job_name"] == "ikd"]
        (sd,) = job["dns_sd_configs"]
        self.assertEqual(sd["names"], ["ikd"])  # the compose service name
        self.assertEqual(sd["type"], "A")
        metrics_port = dockerfile_entrypoint()[
            dockerfile_entrypoint().index("--metrics-listen") + 1]
        self.assertEqual(f"0.0.0.0:{sd['port']}", metrics_port)
        self.assertNotIn("static_configs", job)


class ComposeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        compose = shutil.which("docker-compose")
        if compose is None:
            raise unittest.SkipTest(
                "docker-compose missing: install the Debian package "
                "docker-compose (scripts/setup.sh)")
        cls.path = os.path.join(DOCKER, "compose.yaml")
        done = ecoutil.run([compose, "-f", cls.path, "config"], timeout=60)
        cls.config_rc = done.returncode
        cls.config_output = done.stdout + done.stderr
        cls.config = yaml.safe_load(done.stdout) if done.returncode == 0 \
            else None
        cls.compose = compose

    def test_docker_compose_config_passes(self):
        self.assertEqual(self.config_rc, 0, self.config_output)
        self.assertEqual(set(self.config["services"]),
                         {"ikd", "edge", "prometheus", "grafana", "load"})

    def test_docker_compose_rejects_a_broken_file(self):
        with ecoutil.temp_dir("ik-compose-") as tmp:
            bad = os.path.join(tmp, "compose.yaml")
            with open(bad, "w") as f:
                f.write("services:\n  ikd:\n    image: ikd\n"
                        "    ports: [{bogus: 1}]\n")
            self.assertNotEqual(ecoutil.run([self.compose, "-f", bad,
                                             "config"]).returncode, 0)

    def test_ikd_scales(self):
        ikd = self.config["services"]["ikd"]
        # --scale ikd=3 needs no fixed host port (a range would also do).
        for port in ikd.get("ports", []):
            self.assertRegex(host_port(port)[1], r"^(|\d+-\d+)$", port)
        self.assertNotIn("container_name", ikd)
        self.assertEqual(ikd["build"]["dockerfile"], "docker/Dockerfile")
        self.assertEqual(os.path.realpath(ikd["build"]["context"]),
                         os.path.realpath(ecoutil.SOURCE_DIR))
        self.assertEqual(set(ikd["expose"]), {"50051", "9464", "8080"})
        # Only the HTTP gateway is published: loopback, a host port range
        # from 8080 (one port per replica), container port 8080 (the
        # ENTRYPOINT's --http-listen).
        self.assertEqual([host_port(p) for p in ikd["ports"]],
                         [("127.0.0.1", "8080-8089")])
        (port,) = ikd["ports"]
        target = port["target"] if isinstance(port, dict) else \
            str(port).split("/")[0].rsplit(":", 1)[1]
        http_listen = dockerfile_entrypoint()[
            dockerfile_entrypoint().index("--http-listen") + 1]
        self.assertEqual(f"0.0.0.0:{target}", http_listen)
        self.assertEqual(ikd["healthcheck"]["test"][:3],
                         ["CMD", "ik", "health"])

    def test_host_ports_are_loopback_only(self):
        for name, service in self.config["services"].items():
            for port in service.get("ports", []):
                self.assertEqual(host_port(port)[0], "127.0.0.1",
                                 f"{name}: {port}")

    def test_mounted_files_exist(self):
        mounts = {}
        for name, service in self.config["services"].items():
            for volume in service.get("volumes", []):
                source = volume["source"] if isinstance(volume, dict) \
                    else volume.split(":")[0]
                target = volume["target"] if isinstance(volume, dict) \
                    else volume.split(":")[1]
                self.assertTrue(os.path.exists(source), f"{name}: {source}")
                mounts[(name, target)] = source
        self.assertEqual(
            os.path.realpath(mounts[("prometheus",
                                     "/etc/prometheus/prometheus.yml")]),
            os.path.realpath(os.path.join(DOCKER, "prometheus.yml")))
        provisioning = mounts[("grafana", "/etc/grafana/provisioning")]
        dashboards = mounts[("grafana", "/var/lib/grafana/dashboards")]
        # The provider loads the mounted dashboards; the datasource is the
        # compose Prometheus, with the uid the dashboard uses.
        (provider,) = load_yaml(os.path.join(
            provisioning, "dashboards", "ikd.yml"))["providers"]
        self.assertEqual(provider["options"]["path"],
                         "/var/lib/grafana/dashboards")
        self.assertTrue(os.path.exists(os.path.join(dashboards, "ikd.json")))
        (datasource,) = load_yaml(os.path.join(
            provisioning, "datasources", "prometheus.yml"))["datasources"]
        self.assertEqual(datasource["url"], "http://prometheus:9090")
        self.assertEqual(datasource["type"], "prometheus")
        with open(os.path.join(dashboards, "ikd.json")) as f:
            self.assertIn(f'"uid": "{datasource["uid"]}"', f.read())

    def test_flags_are_ones_the_binaries_take(self):
        services = self.config["services"]
        ikd_args = services["ikd"].get("command", [])
        self.assertEqual(ecoutil.check_flags(
            flags_of(dockerfile_entrypoint()[1:] + ikd_args),
            ecoutil.ikd_flags(), "compose.yaml ikd"), [])
        health = services["ikd"]["healthcheck"]["test"][1:]
        self.assertEqual(ecoutil.check_flags(
            flags_of(health), ecoutil.ik_flags("health"), "healthcheck"), [])
        load = services["load"]
        self.assertEqual(load["entrypoint"], ["ik"])
        command = load["command"]
        self.assertEqual(ecoutil.check_flags(
            flags_of(command), ecoutil.ik_flags(command[0]), "load"), [])
        # Load goes in through the edge, which balances over the replicas.
        self.assertEqual(flag_value(command, "--server"), "edge:50051")

    def test_grpc_from_the_host_goes_through_the_edge(self):
        services = self.config["services"]
        ikd, edge = services["ikd"], services["edge"]
        self.assertEqual(os.path.realpath(edge["build"]["context"]),
                         os.path.realpath(os.path.join(DOCKER, "edge")))
        self.assertEqual(edge["image"], "ikd-edge:latest")
        # The edge publishes gRPC on the host's loopback (50051 unless
        # IKD_EDGE_PORT says otherwise); ikd publishes no gRPC port.
        self.assertEqual([host_port(p) for p in edge["ports"]],
                         [("127.0.0.1", os.environ.get("IKD_EDGE_PORT",
                                                       "50051"))])
        grpc_port = flag_value(dockerfile_entrypoint(), "--listen")
        grpc_port = grpc_port.rsplit(":", 1)[1]
        for port in ikd.get("ports", []):
            self.assertNotIn(grpc_port, str(port))
        # ... and reaches ikd's gRPC port by the service name.
        self.assertEqual(edge["environment"]["EDGE_IKD_ADDRESS"],
                         f"ikd:{grpc_port}")
        self.assertIn(grpc_port, ikd["expose"])
        with open(os.path.join(DOCKER, "edge", "haproxy.cfg"),
                  encoding="utf-8") as f:
            self.assertIn('"${EDGE_IKD_ADDRESS}"', f.read())

    def test_ikd_runs_with_the_compose_arguments(self):
        # The container's command line (entrypoint + command), on loopback.
        argv = [a.replace("0.0.0.0:50051", "127.0.0.1:0")
                 .replace("0.0.0.0:9464", "127.0.0.1:0")
                 .replace("0.0.0.0:8080", "127.0.0.1:0")
                for a in dockerfile_entrypoint()[1:]]
        command = list(self.config["services"]["ikd"].get("command", []))
        if "--verify-sample" in command and \
                "--verify-sample" not in ecoutil.ikd_flags():
            i = command.index("--verify-sample")
            del command[i:i + 2]
            print("NOTE: running without --verify-sample (not in ikd yet)")
        with ecoutil.Ikd(argv + command) as ikd:
            done = ecoutil.run([ecoutil.IK, "health", "--server",
                                ikd.grpc_address], timeout=30)
            self.assertEqual(done.stdout, "SERVING\n", done.stderr)
            self.assertTrue(ikd.http_address, ikd.stderr())
            self.assertEqual(ecoutil.http_get(ikd.http_address, "/healthz"),
                             (200, '{"status":"SERVING"}\n'))


class KubernetesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.docs = []
        for path in sorted(glob.glob(os.path.join(DOCKER, "k8s", "*.yaml"))):
            with open(path, encoding="utf-8") as f:
                for doc in yaml.safe_load_all(f):
                    if doc is not None:
                        cls.docs.append((os.path.basename(path), doc))
        cls.by_kind = {}
        for _, doc in cls.docs:
            cls.by_kind.setdefault(doc["kind"], []).append(doc)

    def test_every_document_is_a_manifest(self):
        self.assertGreaterEqual(len(self.docs), 4)
        for path, doc in self.docs:
            self.assertRegex(doc["apiVersion"], r"^([a-z.]+/)?v\d", path)
            self.assertTrue(doc["metadata"]["name"], path)
            self.assertIn("spec", doc, path)

    def test_yaml_loader_rejects_broken_yaml(self):
        with self.assertRaises(yaml.YAMLError):
            yaml.safe_load("kind: Service\n spec: [\n")

    def deployment(self):
        (deployment,) = self.by_kind["Deployment"]
        return deployment

    def test_headless_service_selects_the_pods(self):
        (service,) = self.by_kind["Service"]
        self.assertEqual(service["spec"]["clusterIP"], "None")
        deployment = self.deployment()
        labels = deployment["spec"]["template"]["metadata"]["labels"]
        selector = service["spec"]["selector"]
        self.assertTrue(selector.items() <= labels.items())
        self.assertTrue(deployment["spec"]["selector"]["matchLabels"].items()
                        <= labels.items())
        container_ports = {p["name"]: p["containerPort"]
                           for c in self.containers().values()
                           for p in c["ports"]}
        self.assertEqual(container_ports,
                         {"grpc": 50051, "metrics": 9464, "http": 8080,
                          "edge-metrics": 8404})
        # The Service's gRPC port is the edge's.
        self.assertIn("grpc", [p["name"] for p in
                               self.containers()["edge"]["ports"]])
        for port in service["spec"]["ports"]:
            self.assertIn(port["targetPort"], container_ports)
        (budget,) = self.by_kind["PodDisruptionBudget"]
        self.assertLess(budget["spec"]["minAvailable"],
                        deployment["spec"]["replicas"])

    def containers(self):
        return {c["name"]: c for c in
                self.deployment()["spec"]["template"]["spec"]["containers"]}

    def test_edge_sidecar_is_the_way_in(self):
        ikd, edge = self.containers()["ikd"], self.containers()["edge"]
        self.assertEqual(ikd["command"][0], "ikd")
        # ikd's gRPC on the pod's loopback, the edge pointing at it.
        listen = flag_value(ikd["command"], "--listen")
        self.assertTrue(listen.startswith("127.0.0.1:"), listen)
        env = {e["name"]: e["value"] for e in edge["env"]}
        self.assertEqual(env["EDGE_IKD_ADDRESS"], listen)
        self.assertEqual(env["EDGE_IKD_SERVERS"], "1")
        self.assertEqual(edge["image"], "ikd-edge:latest")

    def test_probes_use_the_health_service(self):
        ikd, edge = self.containers()["ikd"], self.containers()["edge"]
        readiness = edge["readinessProbe"]["grpc"]
        self.assertEqual(readiness["port"], 50051)
        self.assertEqual(readiness["service"], "ik.v1.IkService")
        liveness = ikd["livenessProbe"]["exec"]["command"]
        self.assertEqual(liveness[:2], ["ik", "health"])
        self.assertEqual(flag_value(liveness, "--server"),
                         flag_value(ikd["command"], "--listen"))
        self.assertEqual(ecoutil.check_flags(
            flags_of(liveness), ecoutil.ik_flags("health"), "livenessProbe"),
            [])
        self.assertEqual(ecoutil.check_flags(
            flags_of(ikd["command"][1:] + ikd["args"]), ecoutil.ikd_flags(),
            "k8s command and args"), [])

    def test_runs_as_the_image_user(self):
        for _, doc in self.docs:
            spec = doc["spec"].get("template", {}).get("spec")
            if not spec:
                continue
            self.assertTrue(spec["securityContext"]["runAsNonRoot"])
            for container in spec["containers"]:
                uid = container.get("securityContext", {}).get(
                    "runAsUser", spec["securityContext"]["runAsUser"])
                self.assertEqual(str(uid), image_uid(container["image"]),
                                 container["name"])
                self.assertFalse(container["securityContext"]
                                 ["allowPrivilegeEscalation"])

    def test_load_job_balances_over_the_headless_service(self):
        (job,) = self.by_kind["Job"]
        (container,) = job["spec"]["template"]["spec"]["containers"]
        args = container["args"]
        self.assertEqual(container["command"], ["ik"])
        server = args[args.index("--server") + 1]
        (service,) = self.by_kind["Service"]
        self.assertRegex(server, rf"^dns:///{service['metadata']['name']}"
                                 r"(\.[a-z0-9.-]+)?:50051$")
        self.assertEqual(args[args.index("--lb") + 1], "round_robin")
        self.assertEqual(ecoutil.check_flags(
            flags_of(args), ecoutil.ik_flags(args[0]), "load Job"), [])


if __name__ == "__main__":
    ecoutil.main()
