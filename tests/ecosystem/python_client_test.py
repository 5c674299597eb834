#!/usr/bin/python3
"""Other languages: the Python example client (client/python/ik_client.py)
answers exactly as the C++ `ik` client does, and a Python program discovers
the API through server reflection (stubs generated at test time from
proto/ and tests/protos/ with protoc + grpc_python_plugin).
"""

import csv
import io
import json
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ecoutil  # noqa: E402

grpc = ecoutil.require_module("grpc", "python3-grpcio")
ecoutil.require_module("google.protobuf", "python3-protobuf")
from google.protobuf import descriptor_pb2, descriptor_pool  # noqa: E402
from google.protobuf import message_factory  # noqa: E402

CLIENT = ecoutil.source("client", "python", "ik_client.py")
LIMB = ["--upper", "104", "--lower", "185"]
# One target per outcome, both bends, a moved root.
SOLVE_CASES = [
    ["--target", "150,160"],                      # REACHED
    ["--target", "150,160", "--bend", "negative"],
    ["--target", "400,0"],                        # TOO_FAR
    ["--target", "50,0"],                         # TOO_CLOSE
    ["--target", "289,0"],                        # REACHED_SINGULAR
    ["--target", "0,0"],                          # TARGET_AT_ROOT
    ["--target=-20,310", "--root=-30,20"],        # REACHED, moved root
]
BATCH_INPUT = "x,y\n225,0\n400,0\n0,0\n50,0\n289,0\n-100.5,-42.25\n1e-3,7\n"


def message_class(pool, name):
    descriptor = pool.FindMessageTypeByName(name)
    get = getattr(message_factory, "GetMessageClass", None)
    if get:
        return get(descriptor)
    return message_factory.MessageFactory(pool).GetPrototype(descriptor)


# Two chains of the classic limb (104, 185) with identity joint frames along
# +x: the golden triangle (target 225 away) and one out of reach.
_AXES = '"xAxis":{"x":1},"yAxis":{"y":1},"zAxis":{"z":1}'
JOINTS_INPUT = "".join(
    '{"rootJoint":{' + _AXES + '},"elbowJoint":{' + _AXES +
    ',"origin":{"x":104}},"endJoint":{' + _AXES +
    ',"origin":{"x":289}},"target":' + target + ',"pole":{"y":100}}\n' +
    blank
    for target, blank in (('{"x":225}', "\n"), ('{"x":400,"z":3}', "")))


class PythonClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = ecoutil.temp_dir("ik-pystubs-")
        cls.stubs = cls.tmp.name
        ecoutil.generate_python_stubs(cls.stubs, ["ik/v1/ik.proto"],
                                      ecoutil.source("proto"))
        ecoutil.generate_reflection_stubs(cls.stubs)
        cls.ikd = ecoutil.Ikd()

    @classmethod
    def tearDownClass(cls):
        cls.ikd.stop()
        cls.tmp.cleanup()

    def python_client(self, *args, stubs=True, input_text=None):
        argv = [sys.executable, CLIENT, "--server", self.ikd.grpc_address]
        if stubs:
            argv += ["--stubs", self.stubs]
        return ecoutil.run(argv + list(args), input_text=input_text,
                           timeout=60, check=True).stdout

    def cpp_client(self, *args, input_text=None):
        return ecoutil.run([ecoutil.IK, *args, "--server",
                            self.ikd.grpc_address], input_text=input_text,
                           timeout=60, check=True).stdout

    def test_solve_matches_the_cpp_client(self):
        outcomes = set()
        for case in SOLVE_CASES:
            with self.subTest(case=case):
                python = json.loads(self.python_client("solve", *LIMB, *case))
                cpp = json.loads(self.cpp_client("solve", *LIMB, *case,
                                                 "--json"))
                self.assertEqual(python, cpp)
                outcomes.add(python["outcome"])
        self.assertEqual(outcomes, {"REACHED", "TOO_FAR", "TOO_CLOSE",
                                    "REACHED_SINGULAR", "TARGET_AT_ROOT"})

    def test_solve_generates_its_own_stubs(self):
        python = json.loads(self.python_client("solve", *LIMB, "--target",
                                               "225,0", stubs=False))
        self.assertEqual(python["outcome"], "REACHED")
        self.assertLess(python["missDistance"], 1e-9)

    def test_timeout_without_seconds_is_a_hidden_alias(self):
        case = SOLVE_CASES[0]
        expected = self.python_client("--timeout-seconds", "5", "solve",
                                      *LIMB, *case)
        self.assertEqual(self.python_client("--timeout", "5", "solve", *LIMB,
                                            *case), expected)
        usage = ecoutil.run([sys.executable, CLIENT, "--help"], timeout=60,
                            check=True).stdout
        self.assertIn("--timeout-seconds", usage)
        self.assertNotIn("--timeout ", usage)

    def test_batch_matches_the_cpp_client(self):
        python = list(csv.reader(io.StringIO(self.python_client(
            "batch", *LIMB, "--in", "-", input_text=BATCH_INPUT))))
        cpp = list(csv.reader(io.StringIO(self.cpp_client(
            "batch", *LIMB, "--in", "-", "--out", "-",
            input_text=BATCH_INPUT))))
        self.assertEqual(python[0], cpp[0])  # the same header
        self.assertEqual(len(python), 1 + BATCH_INPUT.count("\n") - 1)
        self.assertEqual(len(python), len(cpp))
        for p, c in zip(python[1:], cpp[1:]):
            self.assertEqual(p[2], c[2])  # outcome
            self.assertEqual([float(v) for v in p[:2] + p[3:]],
                             [float(v) for v in c[:2] + c[3:]], (p, c))

    def test_batch_answer_fields_match_the_cpp_client(self):
        for fields in ("angles,outcome", "outcome", "end,miss_distance"):
            with self.subTest(fields=fields):
                python = self.python_client(
                    "batch", *LIMB, "--in", "-", "--answer-fields", fields,
                    input_text=BATCH_INPUT)
                cpp = self.cpp_client(
                    "batch", *LIMB, "--in", "-", "--out", "-",
                    "--answer-fields", fields, input_text=BATCH_INPUT)
                python_rows = list(csv.reader(io.StringIO(python)))
                cpp_rows = list(csv.reader(io.StringIO(cpp)))
                self.assertEqual(python_rows[0], cpp_rows[0])
                self.assertLess(len(python_rows[0]), 8)
                self.assertEqual(len(python_rows), len(cpp_rows))
                for p, c in zip(python_rows[1:], cpp_rows[1:]):
                    self.assertEqual(p[2], c[2])  # outcome
                    self.assertEqual([float(v) for v in p[:2] + p[3:]],
                                     [float(v) for v in c[:2] + c[3:]])
        bad = ecoutil.run([sys.executable, CLIENT, "--server",
                           self.ikd.grpc_address, "--stubs", self.stubs,
                           "batch", *LIMB, "--in", "-", "--answer-fields",
                           "angles,elbow"], input_text=BATCH_INPUT,
                          timeout=60)
        self.assertEqual(bad.returncode, 2, bad.stderr)
        self.assertIn("--answer-fields", bad.stderr)
        self.assertIn("'elbow'", bad.stderr)

    def test_joints_match_the_cpp_client(self):
        python = [json.loads(line) for line in self.python_client(
            "joints", "--in", "-", input_text=JOINTS_INPUT).splitlines()]
        cpp = [json.loads(line) for line in self.cpp_client(
            "joints", "--in", "-", input_text=JOINTS_INPUT).splitlines()]
        self.assertEqual(len(python), JOINTS_INPUT.count("{\"rootJoint\""))
        self.assertEqual(python, cpp)
        self.assertEqual([answer["outcome"] for answer in python],
                         ["REACHED", "TOO_FAR"])
        bad = ecoutil.run([sys.executable, CLIENT, "--server",
                           self.ikd.grpc_address, "--stubs", self.stubs,
                           "joints", "--in", "-"],
                          input_text=JOINTS_INPUT + "{\"wieght\": 1}\n",
                          timeout=60)
        self.assertEqual(bad.returncode, 2, bad.stderr)
        self.assertIn("line 4: not a JSON ik.v1.SolveJointsRequest", bad.stderr)

    def test_python_client_reports_an_rpc_error(self):
        done = ecoutil.run([sys.executable, CLIENT, "--stubs", self.stubs,
                            "--server", self.ikd.grpc_address, "solve",
                            "--upper", "-1", "--lower", "1", "--target", "1,1"])
        self.assertEqual(done.returncode, 1)
        self.assertIn("INVALID_ARGUMENT", done.stderr)
        self.assertIn("limb.upper_length", done.stderr)

    # --- reflection -------------------------------------------------------
    def reflect(self, **request):
        from ik_test_reflection import reflection_pb2, reflection_pb2_grpc
        with grpc.insecure_channel(self.ikd.grpc_address) as channel:
            stub = reflection_pb2_grpc.ServerReflectionStub(channel)
            (response,) = list(stub.ServerReflectionInfo(
                iter([reflection_pb2.ServerReflectionRequest(**request)]),
                timeout=10))
            return response

    def test_reflection_lists_the_services(self):
        names = {s.name for s in self.reflect(
            list_services="").list_services_response.service}
        self.assertIn("ik.v1.IkService", names)
        self.assertIn("grpc.health.v1.Health", names)

    def file_of(self, symbol):
        response = self.reflect(file_containing_symbol=symbol)
        files = []
        for raw in response.file_descriptor_response.file_descriptor_proto:
            files.append(descriptor_pb2.FileDescriptorProto.FromString(raw))
        return files

    def test_reflection_describes_ik_service(self):
        files = {f.name: f for f in self.file_of("ik.v1.IkService")}
        ik = files["ik/v1/ik.proto"]
        self.assertEqual(ik.package, "ik.v1")
        (service,) = [s for s in ik.service if s.name == "IkService"]
        methods = {m.name: (m.input_type, m.output_type, m.client_streaming,
                            m.server_streaming) for m in service.method}
        self.assertEqual(methods, {
            "Solve": (".ik.v1.SolveRequest", ".ik.v1.SolveResponse",
                      False, False),
            "SolveBatch": (".ik.v1.SolveBatchRequest",
                           ".ik.v1.SolveBatchResponse", False, False),
            "SolveStream": (".ik.v1.SolveRequest", ".ik.v1.SolveResponse",
                            True, True),
            "Solve3": (".ik.v1.Solve3Request", ".ik.v1.Solve3Response",
                       False, False),
            "Solve3Batch": (".ik.v1.Solve3BatchRequest",
                            ".ik.v1.Solve3BatchResponse", False, False),
            "Solve3Stream": (".ik.v1.Solve3Request",
                             ".ik.v1.Solve3Response", True, True),
        })
        # (grpc.health.v1.Health is listed, but whether reflection can
        # describe it depends on whether health.proto's descriptors happen
        # to be linked into ikd, so only ik.v1 is described here.)

    def test_reflection_is_enough_to_call_solve(self):
        # A generic tool's path: descriptors from the server, no ik stubs.
        pool = descriptor_pool.DescriptorPool()
        for file in self.file_of("ik.v1.IkService"):
            pool.Add(file)
        request_class = message_class(pool, "ik.v1.SolveRequest")
        response_class = message_class(pool, "ik.v1.SolveResponse")
        request = request_class()
        request.limb.upper_length = 104
        request.limb.lower_length = 185
        request.target.x, request.target.y = 150, 160
        with grpc.insecure_channel(self.ikd.grpc_address) as channel:
            solve = channel.unary_unary(
                "/ik.v1.IkService/Solve",
                request_serializer=request_class.SerializeToString,
                response_deserializer=response_class.FromString)
            response = solve(request, timeout=10)
        outcome = pool.FindEnumTypeByName("ik.v1.Outcome")
        self.assertEqual(outcome.values_by_number[response.outcome].name,
                         "REACHED")
        cpp = json.loads(self.cpp_client("solve", *LIMB, "--target",
                                         "150,160", "--json"))
        self.assertEqual(response.pose.shoulder_angle,
                         cpp["pose"]["shoulderAngle"])
        self.assertEqual(response.pose.end.x, cpp["pose"]["end"]["x"])

    def test_reflection_reports_an_unknown_symbol(self):
        response = self.reflect(file_containing_symbol="ik.v1.NoSuchService")
        self.assertEqual(response.error_response.error_code,
                         grpc.StatusCode.NOT_FOUND.value[0])


if __name__ == "__main__":
    ecoutil.main()
