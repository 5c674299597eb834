"""Runs a test program against the ikd container image (label container).

usage: run_against_image.py PROGRAM [ARG...]

Finds or starts the Docker engine as the other container tests do
(docker_engine.py), builds docker_engine.IMAGE when it is missing, and runs
PROGRAM with IK_IKD_IMAGE set to it: tests/process_util.h then starts every
ikd as `docker run --network host ... IMAGE` instead of the built binary, so
a C++ test of the binary (tests/slow_client_test.cc as container.slow_clients)
checks the image unchanged. The host network, not published ports, because
docker-proxy would make every loopback client one source address and
per-address caps could not be tested; ikd binds 127.0.0.1 only.

Containers the program leaves behind (labelled ikd.test=process_util, e.g.
after a crash) are removed, and the run fails. Exit code: PROGRAM's, 1 for
a left container or a time-out, 77 when no engine can run outside CI.
"""

import os
import subprocess
import sys
import unittest

import docker_engine
import ecoutil
from docker_engine import IMAGE, docker

# tests/process_util.h's kIkdContainerLabel.
CONTAINER_LABEL = "ikd.test=process_util"
PROGRAM_TIMEOUT_SECONDS = 600


def leftover_containers():
    return docker("ps", "--all", "--quiet", "--filter",
                  f"label={CONTAINER_LABEL}").stdout.split()


def run(program):
    """PROGRAM's exit code with IK_IKD_IMAGE=IMAGE; 1 on a time-out."""
    env = dict(os.environ, IK_IKD_IMAGE=IMAGE)
    docker_engine.log(f"running {os.path.basename(program[0])} against "
                      f"{IMAGE} (docker run --network host)")
    try:
        return subprocess.run(program, env=env,
                              timeout=PROGRAM_TIMEOUT_SECONDS).returncode
    except subprocess.TimeoutExpired:
        docker_engine.log(f"{program[0]} killed after "
                          f"{PROGRAM_TIMEOUT_SECONDS} s")
        return 1


def main(program):
    try:
        engine = docker_engine.Engine().start()
    except unittest.SkipTest as skip:
        print("SKIP:", skip)
        return ecoutil.SKIP
    try:
        if not docker_engine.image_exists(IMAGE):
            docker_engine.log(f"{IMAGE} missing: building")
            docker_engine.build_image()
        code = run(program)
        left = leftover_containers()
        if left:
            docker_engine.log(f"containers left behind, removing: "
                              f"{' '.join(left)}")
            docker("rm", "--force", *left, timeout=120)
            code = code or 1
        return code
    finally:
        engine.stop()


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1:]))
