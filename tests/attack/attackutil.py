"""Shared helpers of the attack tests (tests/attack/*_test.py): hostile
HTTP/2 clients from other loopback addresses, a probe that must keep being
answered, and ikd's memory and descriptors.

Run by CTest under /usr/bin/python3 (tests/CMakeLists.txt, "attack"
section) with the environment of tests/ecosystem/ecoutil.py. Attackers bind
127.0.0.2 and up, so that ikd's per-address cap never refuses the probe,
which connects from 127.0.0.1. Every loop is bounded in count and time.
"""

import ctypes
import os
import socket
import struct
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", "ecosystem"))
import ecoutil  # noqa: E402,F401  (re-exported for the tests)

grpc = ecoutil.require_module("grpc", "python3-grpcio")
ecoutil.require_module("google.protobuf", "python3-protobuf")
h2 = ecoutil.require_module("h2", "python3-h2")
import h2.config  # noqa: E402
import h2.connection  # noqa: E402
import h2.errors  # noqa: E402

_STUBS = ecoutil.temp_dir("ik-attack-stubs-")
ecoutil.generate_python_stubs(_STUBS.name, ["ik/v1/ik.proto"],
                              ecoutil.source("proto"))
import ik.v1.ik_pb2 as ik_pb2  # noqa: E402
import ik.v1.ik_pb2_grpc as ik_pb2_grpc  # noqa: E402

# The probe's bound: a normal Solve must be answered within this, in seconds.
PROBE_DEADLINE_SECONDS = 1.0
# RSS bound of the tests' ikd: --max-memory-mb plus this allowance, in MiB.
MAX_MEMORY_MB = 128
RSS_ALLOWANCE_MIB = 64
SOLVE_PATH = "/ik.v1.IkService/Solve"


def attacker_address(index):
    """127.0.0.2, 127.0.0.3, ... (index 0, 1, ...)."""
    return f"127.0.0.{2 + index}"


def solve_request():
    request = ik_pb2.SolveRequest()
    request.limb.upper_length = 104
    request.limb.lower_length = 185
    request.target.x = 150
    request.target.y = 160
    return request


def grpc_frame(message):
    """A gRPC length-prefixed message (uncompressed)."""
    body = message.SerializeToString()
    return b"\0" + struct.pack(">I", len(body)) + body


def probe(address, fresh=True):
    """Seconds one normal Solve took (raises when it failed or took longer
    than PROBE_DEADLINE_SECONDS). `fresh` opens a new connection."""
    options = [("grpc.use_local_subchannel_pool", 1)] if fresh else []
    start = time.monotonic()
    with grpc.insecure_channel(address, options=options) as channel:
        stub = ik_pb2_grpc.IkServiceStub(channel)
        response = stub.Solve(solve_request(),
                              timeout=PROBE_DEADLINE_SECONDS)
    elapsed = time.monotonic() - start
    if response.outcome != ik_pb2.REACHED:
        raise AssertionError(f"probe answered {response}")
    return elapsed


class Prober:
    """Probes `address` every `interval` seconds on a thread; failures and
    the worst time are kept for the test to assert."""

    def __init__(self, address, interval=0.2, fresh=True):
        self.address = address
        self.interval = interval
        self.fresh = fresh
        self.times = []
        self.failures = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        while not self._stop.is_set():
            try:
                self.times.append(probe(self.address, self.fresh))
            except Exception as e:  # noqa: BLE001  (any failure counts)
                self.failures.append(f"{time.strftime('%X')}: {e!r:.300}")
            self._stop.wait(self.interval)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join(10)

    def worst(self):
        return max(self.times) if self.times else float("inf")


def connect_from(source_ip, address, timeout=5.0):
    """A TCP connection to "host:port" from `source_ip`."""
    host, port = address.rsplit(":", 1)
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        sock.settimeout(timeout)
        sock.bind((source_ip, 0))
        sock.connect((host, int(port)))
    except OSError:
        sock.close()
        raise
    return sock


class RawH2:
    """A hand-driven HTTP/2 client connection (python3-h2) from
    `source_ip`: the attack tests send frames gRPC clients never would."""

    def __init__(self, source_ip, address, send_preface=True):
        self.address = address
        self.sock = connect_from(source_ip, address)
        self.conn = h2.connection.H2Connection(
            h2.config.H2Configuration(client_side=True,
                                      header_encoding="utf-8",
                                      validate_outbound_headers=False,
                                      normalize_outbound_headers=False))
        if send_preface:
            self.conn.initiate_connection()
            try:
                self.flush()
            except OSError:
                self.close()
                raise

    def flush(self):
        data = self.conn.data_to_send()
        if data:
            self.sock.sendall(data)

    def request_headers(self, extra=()):
        return [(":method", "POST"), (":scheme", "http"),
                (":path", SOLVE_PATH), (":authority", self.address),
                ("content-type", "application/grpc"), ("te", "trailers"),
                *extra]

    def drain(self, budget=0.0):
        """Reads what the server sent (for up to `budget` seconds), feeding
        h2 so flow-control windows and SETTINGS acks stay valid. False once
        the server has closed the connection."""
        self.sock.settimeout(budget if budget > 0 else 0.0001)
        try:
            while True:
                data = self.sock.recv(65536)
                if not data:
                    return False
                try:
                    self.conn.receive_data(data)
                except h2.exceptions.ProtocolError:
                    return False
                if budget <= 0:
                    continue
        except (BlockingIOError, socket.timeout):
            return True
        except OSError:
            return False
        finally:
            self.flush_quietly()

    def flush_quietly(self):
        try:
            self.flush()
        except OSError:
            pass

    def close(self):
        try:
            self.sock.close()
        except OSError:
            pass


def rss_mib(pid):
    """VmRSS of `pid` in MiB, -1 when unreadable."""
    try:
        with open(f"/proc/{pid}/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return -1.0


class RssSampler:
    """Peak RSS of `pid` (MiB), sampled every 50 ms on a thread; `history`
    keeps one (seconds since start, MiB) sample a second for the output."""

    def __init__(self, pid):
        self.pid = pid
        self.peak = rss_mib(pid)
        self.history = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        start = time.monotonic()
        next_history = start
        while not self._stop.wait(0.05):
            rss = rss_mib(self.pid)
            self.peak = max(self.peak, rss)
            now = time.monotonic()
            if now >= next_history:
                self.history.append((now - start, rss))
                next_history += 1.0

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join(5)

    def summary(self, every_seconds=2):
        """"0s:21 2s:30 ..." (MiB), every `every_seconds` of history."""
        return " ".join(f"{t:.0f}s:{rss:.0f}" for t, rss in
                        self.history[::every_seconds])


def open_fds(pid):
    return len(os.listdir(f"/proc/{pid}/fd"))


_SYS_PIDFD_GETFD = 438  # Linux 5.6 and later, every architecture


def listening_socket_of(pid, port):
    """A duplicate (pidfd_getfd(2)) of the TCP socket process `pid` listens
    on `port` with, or None. The duplicate shares the socket: shutting it
    down breaks the process's listener, as a kernel or descriptor bug
    would."""
    libc = ctypes.CDLL(None, use_errno=True)
    pidfd = os.pidfd_open(pid)
    try:
        for name in os.listdir(f"/proc/{pid}/fd"):
            try:
                if not os.readlink(f"/proc/{pid}/fd/{name}").startswith(
                        "socket:"):
                    continue
            except OSError:
                continue  # closed meanwhile
            fd = libc.syscall(_SYS_PIDFD_GETFD, pidfd, int(name), 0)
            if fd < 0:
                raise OSError(ctypes.get_errno(), "pidfd_getfd")
            sock = socket.socket(fileno=fd)
            if (sock.type == socket.SOCK_STREAM
                    and sock.getsockopt(socket.SOL_SOCKET,
                                        socket.SO_ACCEPTCONN)
                    and sock.getsockname()[1] == port):
                return sock
            sock.detach()
            os.close(fd)
    finally:
        os.close(pidfd)
    return None


def wait_until(predicate, timeout, interval=0.1):
    """ecoutil.wait_until, polling faster: attacks change state quickly."""
    return ecoutil.wait_until(predicate, timeout, interval)


def metric(ikd, name, **labels):
    return ecoutil.metric_sum(ikd.scrape(), name, **labels)


def main():
    try:
        ecoutil.main()
    finally:
        _STUBS.cleanup()


def rapid_reset(source_ips, address, seconds, max_streams=2_000_000,
                with_message=True, batch=100, streams_per_second=0):
    """CVE-2023-44487: one connection from each of `source_ips`, taken in
    turn, opens Solve streams and resets each at once (HEADERS [+ DATA],
    RST_STREAM CANCEL), `batch` per write, for `seconds` or `max_streams`.
    A connection ikd closes is reopened (ikd may refuse for a while).
    `streams_per_second` > 0 paces the attack. Returns (streams reset,
    connections opened)."""
    body = grpc_frame(solve_request())
    give_up = time.monotonic() + seconds
    sent = 0
    connections = 0
    clients = [None] * len(source_ips)
    start = time.monotonic()
    while sent < max_streams and time.monotonic() < give_up:
        if streams_per_second > 0:
            ahead = sent / streams_per_second - (time.monotonic() - start)
            if ahead > 0:
                time.sleep(ahead)
        for i, source_ip in enumerate(source_ips):
            client = clients[i]
            if client is None:
                try:
                    client = RawH2(source_ip, address)
                    connections += 1
                    client.drain(0.01)
                except OSError:
                    continue
            try:
                for _ in range(batch):
                    stream = client.conn.get_next_available_stream_id()
                    client.conn.send_headers(stream, client.request_headers())
                    if with_message:
                        client.conn.send_data(stream, body)
                    client.conn.reset_stream(stream,
                                             h2.errors.ErrorCodes.CANCEL)
                    sent += 1
                client.flush()
                alive = client.drain()
            except (OSError, h2.exceptions.H2Error):
                alive = False
            if not alive:
                client.close()
                client = None
            clients[i] = client
        if all(c is None for c in clients):
            time.sleep(0.05)  # every address refused for now
    for client in clients:
        if client is not None:
            client.close()
    return sent, connections


def run_attackers(target, argument_lists, niceness=0, **kwargs):
    """Runs target(*arguments, **kwargs) for each of `argument_lists` in
    child processes at once (Python threads would share one core); returns
    their results. `niceness` > 0 lowers the children's CPU priority (see
    edge_proxy_test.py)."""
    import multiprocessing
    with multiprocessing.get_context("fork").Pool(
            len(argument_lists), initializer=os.nice,
            initargs=(niceness,)) as pool:
        results = [pool.apply_async(target, arguments, kwargs)
                   for arguments in argument_lists]
        return [r.get(timeout=600) for r in results]
