#!/usr/bin/python3
"""Example Python client of ikd (ik.v1.IkService): one target, or a batch.

Uses Debian's packages only: python3-grpcio and python3-protobuf, with the
stubs generated from proto/ by protoc (protobuf-compiler) and
grpc_python_plugin (protobuf-compiler-grpc), or by grpc_tools.protoc when
that is installed.

  python3 client/python/ik_client.py --server 127.0.0.1:50051 \\
      solve --upper 104 --lower 185 --target 150,160
  printf 'x,y\\n225,0\\n400,0\\n' | python3 client/python/ik_client.py \\
      batch --upper 104 --lower 185 --in -

  python3 client/python/ik_client.py joints --in chains.jsonl

`joints` reads one SolveJointsRequest per line as protobuf JSON (a file or
-), sends them as one SolveJointsBatch call and prints one
SolveJointsResponse per line as JSON (every field, zeros included), as
`ik joints` does.

A negative coordinate needs the = form (--target=-20,310), as argparse
reads "-20,310" as a flag.

`solve` prints the SolveResponse as protobuf JSON (zero values included, as
`ik solve --json` does); `batch` prints the same CSV as `ik batch`: the
header x,y,outcome,shoulder_angle,elbow_angle,miss_distance,end_x,end_y and
one row per target, numbers printed so they read back exactly. Angles are
radians; lengths and positions are limb units. `batch --answer-fields
angles,outcome` asks SolveBatch for those arrays only (answer_fields) and
prints x,y,outcome and their columns, as `ik batch --answer-fields` does.

Without --stubs DIR the stubs are generated into a temporary directory at
start; with it, DIR must hold ik/v1/ik_pb2.py and ik/v1/ik_pb2_grpc.py
(generate them once with --generate-stubs DIR).
"""

import argparse
import csv
import importlib
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile

PROTO_ROOT = os.path.normpath(
    os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                 "proto"))
GRPC_PYTHON_PLUGIN = "/usr/bin/grpc_python_plugin"


def generate_stubs(out_dir, protos=("ik/v1/ik.proto",), proto_root=PROTO_ROOT):
    """Writes <name>_pb2.py and <name>_pb2_grpc.py for `protos` into out_dir.

    Prefers protoc + grpc_python_plugin (the versions Debian's python3-grpcio
    and python3-protobuf match); falls back to grpc_tools.protoc.
    """
    protoc = shutil.which("protoc")
    if protoc and os.access(GRPC_PYTHON_PLUGIN, os.X_OK):
        argv = [protoc, "--plugin=protoc-gen-grpc_python=" + GRPC_PYTHON_PLUGIN,
                "--grpc_python_out=" + out_dir]
    else:
        try:
            importlib.import_module("grpc_tools.protoc")
        except ImportError:
            raise RuntimeError(
                "cannot generate stubs: need protoc (protobuf-compiler) and "
                "/usr/bin/grpc_python_plugin (protobuf-compiler-grpc), or "
                "python3-grpc-tools")
        argv = [sys.executable, "-m", "grpc_tools.protoc",
                "--grpc_python_out=" + out_dir]
    argv += ["-I", proto_root, "--python_out=" + out_dir, *protos]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=60)
    if done.returncode != 0:
        raise RuntimeError("stub generation failed: " + " ".join(argv) + "\n" +
                           done.stderr)


def import_stubs(stubs_dir):
    """Returns (ik_pb2, ik_pb2_grpc) from stubs_dir."""
    if stubs_dir not in sys.path:
        sys.path.insert(0, stubs_dir)
    return (importlib.import_module("ik.v1.ik_pb2"),
            importlib.import_module("ik.v1.ik_pb2_grpc"))


def parse_point(flag, text):
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        return float(parts[0]), float(parts[1])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{flag}: expected X,Y, got {text!r}") from None


def fill_limb(pb, limb, args):
    limb.upper_length = args.upper
    limb.lower_length = args.lower
    limb.root.x, limb.root.y = args.root


def bend_value(pb, name):
    return pb.BEND_NEGATIVE if name == "negative" else pb.BEND_POSITIVE


def solve(pb, stub, args, timeout):
    """One Solve call; returns the SolveResponse."""
    request = pb.SolveRequest()
    fill_limb(pb, request.limb, args)
    request.target.x, request.target.y = args.target
    request.bend = bend_value(pb, args.bend)
    request.tolerance = args.tolerance
    return stub.Solve(request, timeout=timeout)


# The CSV columns after x,y,outcome, in `ik batch`'s order, by the
# --answer-fields name that asks for them (this client sends no stretch or
# soften, so their names add no column).
BATCH_COLUMNS = (("angles", ("shoulder_angle", "elbow_angle")),
                 ("miss_distance", ("miss_distance",)),
                 ("end", ("end_x", "end_y")))
ANSWER_FIELD_PREFIX = "BATCH_ANSWER_FIELD_"


def parse_answer_fields(pb, text):
    """--answer-fields "angles,outcome" as BatchAnswerField values; None
    (every array) when not given. ValueError names the flag and the name."""
    if text is None:
        return None
    names = [n.lower()[len(ANSWER_FIELD_PREFIX):]
             for n in pb.BatchAnswerField.keys()
             if n not in (ANSWER_FIELD_PREFIX + "UNSPECIFIED",
                          ANSWER_FIELD_PREFIX + "ELBOW")]
    fields = []
    for word in text.split(","):
        name = word.strip()
        if name not in names:
            raise ValueError(f"--answer-fields: expected a comma-separated "
                             f"list of {', '.join(names)}, got {word!r}")
        fields.append(pb.BatchAnswerField.Value(ANSWER_FIELD_PREFIX +
                                                name.upper()))
    return fields


def batch_columns(pb, answer_fields):
    """The column names after x,y,outcome for `answer_fields` (None = all)."""
    asked = None if answer_fields is None else {
        pb.BatchAnswerField.Name(f)[len(ANSWER_FIELD_PREFIX):].lower()
        for f in answer_fields}
    return [column for name, columns in BATCH_COLUMNS
            if asked is None or name in asked for column in columns]


def solve_batch(pb, stub, args, targets, timeout, answer_fields=None):
    """One SolveBatch call for `targets` [(x, y), ...], asking for
    `answer_fields` (None = every array); returns the response."""
    request = pb.SolveBatchRequest()
    fill_limb(pb, request.limb, args)
    request.bend = bend_value(pb, args.bend)
    request.tolerance = args.tolerance
    request.target_x.extend(x for x, _ in targets)
    request.target_y.extend(y for _, y in targets)
    request.answer_fields.extend(answer_fields or [])
    return stub.SolveBatch(request, timeout=timeout)


def read_targets(stream):
    """Reads CSV with the header x,y; returns [(x, y), ...]."""
    rows = [line for line in stream.read().splitlines() if line.strip()]
    reader = csv.reader(rows)
    header = next(reader, None)
    if header is None or [h.strip() for h in header] != ["x", "y"]:
        raise ValueError(f"line 1: expected the header x,y, got {header!r}")
    targets = []
    for number, row in enumerate(reader, start=2):
        if len(row) != 2:
            raise ValueError(f"line {number}: expected x,y, got {row!r}")
        targets.append((float(row[0]), float(row[1])))
    return targets


def read_chains(pb, stream):
    """Reads SolveJointsRequest JSON lines (blank lines skipped); returns
    the requests. ValueError names the line."""
    from google.protobuf import json_format
    chains = []
    for number, line in enumerate(stream.read().splitlines(), start=1):
        if not line.strip():
            continue
        try:
            chains.append(json_format.Parse(line, pb.SolveJointsRequest()))
        except json_format.ParseError as error:
            raise ValueError(f"line {number}: not a JSON "
                             f"ik.v1.SolveJointsRequest: {error}") from None
    return chains


def solve_joints(pb, stub, chains, timeout):
    """One SolveJointsBatch call for `chains`; returns the answers' JSON
    lines, every field printed."""
    from google.protobuf import json_format
    request = pb.SolveJointsBatchRequest()
    request.chains.extend(chains)
    response = stub.SolveJointsBatch(request, timeout=timeout)
    return "".join(
        json.dumps(json_format.MessageToDict(
            chain, including_default_value_fields=True),
            separators=(",", ":")) + "\n"
        for chain in response.chains)


def format_batch(pb, targets, response, answer_fields=None):
    """The `ik batch` CSV for `targets` and their answers: x,y,outcome and
    the columns of `answer_fields` (None = all)."""
    columns = batch_columns(pb, answer_fields)
    out = io.StringIO()
    out.write(",".join(["x", "y", "outcome"] + columns) + "\n")
    for i, (x, y) in enumerate(targets):
        values = [x, y, pb.Outcome.Name(response.outcome[i])]
        values += [getattr(response, column)[i] for column in columns]
        out.write(",".join(v if isinstance(v, str) else repr(v)
                           for v in values) + "\n")
    return out.getvalue()


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Example Python client of ikd (ik.v1.IkService).")
    parser.add_argument("--server", default="127.0.0.1:50051",
                        help="host:port or gRPC target (default %(default)s)")
    parser.add_argument("--timeout-seconds", type=float, default=10.0,
                        dest="timeout",
                        help="deadline per call, seconds (default 10)")
    # 0.1.0's name, kept for this release, unlisted (as ik's --timeout).
    parser.add_argument("--timeout", type=float, dest="timeout",
                        help=argparse.SUPPRESS)
    parser.add_argument("--stubs", metavar="DIR",
                        help="directory with ik/v1/ik_pb2*.py (default: "
                             "generate into a temporary directory)")
    parser.add_argument("--generate-stubs", metavar="DIR",
                        help="only write the stubs into DIR and exit")
    commands = parser.add_subparsers(dest="command")
    joints = commands.add_parser("joints")
    joints.add_argument("--in", dest="input", required=True, metavar="FILE|-",
                        help="SolveJointsRequest JSON lines")
    for name in ("solve", "batch"):
        command = commands.add_parser(name)
        command.add_argument("--upper", type=float, required=True,
                             help="upper bone length, root to elbow, > 0")
        command.add_argument("--lower", type=float, required=True,
                             help="lower bone length, elbow to end, > 0")
        command.add_argument("--root", type=lambda t: parse_point("--root", t),
                             default=(0.0, 0.0), metavar="X,Y")
        command.add_argument("--bend", choices=("positive", "negative"),
                             default="positive")
        command.add_argument("--tolerance", type=float, default=0.0)
        if name == "solve":
            command.add_argument(
                "--target", required=True, metavar="X,Y",
                type=lambda t: parse_point("--target", t))
        else:
            command.add_argument("--in", dest="input", required=True,
                                 metavar="FILE|-",
                                 help="CSV with the header x,y")
            command.add_argument("--answer-fields", metavar="NAME,...",
                                 help="only these answer arrays: angles, "
                                      "end, miss_distance, outcome... "
                                      "(default all)")
    args = parser.parse_args(argv)

    if args.generate_stubs:
        os.makedirs(args.generate_stubs, exist_ok=True)
        generate_stubs(args.generate_stubs)
        return 0
    if args.command is None:
        parser.error("a command is required: solve, batch or joints")

    temporary = None
    stubs_dir = args.stubs
    if stubs_dir is None:
        temporary = tempfile.mkdtemp(prefix="ik-stubs-")
        stubs_dir = temporary
        generate_stubs(stubs_dir)
    try:
        import grpc
        from google.protobuf import json_format
        pb, pb_grpc = import_stubs(stubs_dir)
        with grpc.insecure_channel(args.server) as channel:
            stub = pb_grpc.IkServiceStub(channel)
            try:
                if args.command == "joints":
                    if args.input == "-":
                        chains = read_chains(pb, sys.stdin)
                    else:
                        with open(args.input, encoding="utf-8") as stream:
                            chains = read_chains(pb, stream)
                    sys.stdout.write(solve_joints(pb, stub, chains,
                                                  args.timeout))
                elif args.command == "solve":
                    response = solve(pb, stub, args, args.timeout)
                    print(json.dumps(json_format.MessageToDict(
                        response, including_default_value_fields=True),
                        indent=2))
                else:
                    answer_fields = parse_answer_fields(pb, args.answer_fields)
                    if args.input == "-":
                        targets = read_targets(sys.stdin)
                    else:
                        with open(args.input, encoding="utf-8") as stream:
                            targets = read_targets(stream)
                    response = solve_batch(pb, stub, args, targets,
                                           args.timeout, answer_fields)
                    sys.stdout.write(format_batch(pb, targets, response,
                                                  answer_fields))
            except grpc.RpcError as error:
                rpc = {"solve": "Solve", "batch": "SolveBatch",
                       "joints": "SolveJointsBatch"}[args.command]
                print(f"ik_client: {rpc} failed: {error.code().name}: "
                      f"{error.details()}", file=sys.stderr)
                return 1
            except ValueError as error:
                print(f"ik_client: {error}", file=sys.stderr)
                return 2
    finally:
        if temporary:
            shutil.rmtree(temporary, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
