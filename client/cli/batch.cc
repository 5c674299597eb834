// `ik batch` (planar) and `ik batch3` (spatial): their flags, help and
// handler; see commands.h.
#include "client/batch.h"

#include <cstdint>
#include <iostream>
#include <memory>
#include <string>

#include "client/batch_3d.h"
#include "client/cli/commands.h"
#include "client/cli/shared_flags.h"

namespace ik::client::cli {
namespace {

constexpr char kBatchFooter[] = R"(Input (--in):
  csv    a header row x,y, then one row x,y per target
  jsonl  one JSON object {"x": X, "y": Y} per line (other keys are ignored)
  Blank lines are skipped. Every line is checked before anything is sent.
Output (--out), one result per target in input order:
  csv    header row x,y,outcome,shoulder_angle,elbow_angle,miss_distance,
         end_x,end_y, then one row per target
  jsonl  one JSON object per line with those keys
  x,y echo the target; outcome is the enum name (e.g. REACHED); angles are
  radians; numbers are printed so that they read back exactly. With
  --stretch a stretch_factor column follows, with --soften a soften_distance
  column (in jsonl: keys of those names). --answer-fields keeps x,y,outcome
  and the named columns only (the server then skips the rest): angles
  (shoulder_angle,elbow_angle), miss_distance, end (end_x,end_y),
  stretch_factor, soften_distance, outcome (nothing more).
Targets are sent as SolveBatch calls of --chunk-size targets, one at a time,
each with its own --timeout-seconds deadline.

Exit codes:
  0  every target answered
  1  a call failed ("ik: SolveBatch failed: CODE: message"; the output then
     holds the chunks answered before it) or writing the output failed
  2  usage error, unreadable --in, unwritable --out, or malformed input (the
     message names the line number and the bad value); nothing was sent)";

constexpr char kBatch3Footer[] = R"(Input (--in):
  csv    a header row x,y,z, then one row x,y,z per target
  jsonl  one JSON object {"x": X, "y": Y, "z": Z} per line (other keys are
         ignored)
  Blank lines are skipped. Every line is checked before anything is sent.
Output (--out), one result per target in input order:
  csv    header row x,y,z,outcome,elbow_x,elbow_y,elbow_z,end_x,end_y,end_z,
         elbow_angle,miss_distance, then one row per target
  jsonl  one JSON object per line with those keys
  x,y,z echo the target; outcome is the enum name (e.g. REACHED); elbow_angle
  is the interior bend in radians. With --stretch a stretch_factor column
  follows, with --soften a soften_distance column. --answer-fields keeps
  x,y,z,outcome and the named columns only: elbow, end, angles
  (elbow_angle), miss_distance, stretch_factor, soften_distance, outcome.
Targets are sent as Solve3Batch calls of --chunk-size targets, one at a time,
each with its own --timeout-seconds deadline.

Exit codes:
  0  every target answered
  1  a call failed ("ik: Solve3Batch failed: CODE: message"; the output then
     holds the chunks answered before it) or writing the output failed
  2  usage error, unreadable --in, unwritable --out, or malformed input (the
     message names the line number and the bad value); nothing was sent)";

// The flags of `ik batch` as typed; `command` tells which were given.
struct BatchFlags {
  CLI::App* command = nullptr;
  ConnectionFlags connection;
  LimbFlags limb;
  std::string in;
  std::string out;
  std::string format = "csv";
  std::string chunk = std::to_string(kDefaultChunkSize);
  ReachShapingFlags reach_shaping;
  ReachShapingCliOptions reach_shaping_options{};
  bool spatial = false;  // ik batch3, or ik batch's hidden --3d
  std::string pole;
  std::string answer_fields;  // "" = every column

  bool Given(const char* flag) const { return command->count(flag) > 0; }
};

// --answer-fields into `fields` when given; left empty (every array) when
// not.
absl::Status ParseAnswerFieldsFlag(
    const BatchFlags& flags, bool spatial,
    std::vector<ik::v1::BatchAnswerField>* fields) {
  if (!flags.Given("--answer-fields")) return absl::OkStatus();
  absl::StatusOr<std::vector<ik::v1::BatchAnswerField>> parsed =
      ParseAnswerFields("--answer-fields", flags.answer_fields, spatial);
  if (!parsed.ok()) return parsed.status();
  *fields = *std::move(parsed);
  return absl::OkStatus();
}

absl::StatusOr<BatchCommandOptions> ParseBatchFlags(BatchFlags& flags) {
  BatchCommandOptions options;
  const absl::StatusOr<LimbOptions> limb = ParseLimbOptions(flags.limb);
  if (!limb.ok()) return limb.status();
  options.limb = *limb;
  const absl::StatusOr<BatchFormat> format =
      ParseBatchFormat("--format", flags.format);
  if (!format.ok()) return format.status();
  options.format = *format;
  const absl::StatusOr<std::int64_t> chunk =
      ParseInteger("--chunk-size", flags.chunk, 1, INT32_MAX);
  if (!chunk.ok()) return chunk.status();
  options.chunk_size = *chunk;
  options.in_path = flags.in;
  options.out_path = flags.out;
  NoteGiven(flags.reach_shaping_options, &flags.reach_shaping);
  const absl::StatusOr<ReachShaping> reach_shaping =
      ParseReachShaping(flags.reach_shaping, AngleUnit::kRadians);
  if (!reach_shaping.ok()) return reach_shaping.status();
  options.reach_shaping = *reach_shaping;
  const absl::Status fields =
      ParseAnswerFieldsFlag(flags, /*spatial=*/false, &options.answer_fields);
  if (!fields.ok()) return fields;
  return options;
}

absl::StatusOr<Batch3CommandOptions> ParseBatch3Flags(BatchFlags& flags) {
  if (flags.Given("--bend")) {
    return absl::InvalidArgumentError(
        "--bend: not used by ik batch3 (the pole chooses the side)");
  }
  if (!flags.Given("--pole")) {
    return absl::InvalidArgumentError(
        "--pole: required by ik batch3 (see ik batch3 --help)");
  }
  NoteGiven(flags.reach_shaping_options, &flags.reach_shaping);
  // ik batch's limb flags, as the spatial limb's; --root defaults to the
  // planar "0,0", which is not a spatial point.
  const Limb3Flags limb_flags{
      .upper = flags.limb.upper,
      .lower = flags.limb.lower,
      .root = flags.Given("--root") ? flags.limb.root : "0,0,0",
      .pole = flags.pole,
      .tolerance = flags.limb.tolerance};
  absl::StatusOr<Limb3Options> limb =
      ParseLimb3Flags(limb_flags, flags.reach_shaping, "ik batch3");
  if (!limb.ok()) return limb.status();
  Batch3CommandOptions options;
  options.limb = *std::move(limb);
  const absl::StatusOr<BatchFormat> format =
      ParseBatchFormat("--format", flags.format);
  if (!format.ok()) return format.status();
  const absl::StatusOr<std::int64_t> chunk =
      ParseInteger("--chunk-size", flags.chunk, 1, INT32_MAX);
  if (!chunk.ok()) return chunk.status();
  options.format = *format;
  options.chunk_size = *chunk;
  options.in_path = flags.in;
  options.out_path = flags.out;
  const absl::Status fields =
      ParseAnswerFieldsFlag(flags, /*spatial=*/true, &options.answer_fields);
  if (!fields.ok()) return fields;
  return options;
}

CommandResult RunBatchFlags(BatchFlags& flags) {
  if (!flags.spatial && flags.Given("--pole")) {
    return CommandResult::Usage(
        "--pole: only for a spatial limb (see ik batch3 --help)");
  }
  const absl::StatusOr<ConnectionOptions> connection =
      ParseConnectionFlags(flags.connection);
  if (!connection.ok()) return UsageError(connection.status());
  if (flags.spatial) {
    const absl::StatusOr<Batch3CommandOptions> options =
        ParseBatch3Flags(flags);
    if (!options.ok()) return UsageError(options.status());
    return RunBatch3(*connection, *options, std::cin, std::cout);
  }
  const absl::StatusOr<BatchCommandOptions> options = ParseBatchFlags(flags);
  if (!options.ok()) return UsageError(options.status());
  return RunBatch(*connection, *options, std::cin, std::cout);
}

// Declares `ik batch` (spatial = false) or `ik batch3` on `app`. The two
// share every flag but --pole; the planar one keeps 0.1.0's --3d, hidden,
// which makes it the spatial one.
Command AddBatchSubcommand(CLI::App& app, bool spatial) {
  auto flags = std::make_shared<BatchFlags>();
  flags->spatial = spatial;
  CLI::App* batch =
      spatial ? app.add_subcommand(
                    "batch3",
                    "Solve many targets for one spatial limb with a pole "
                    "(IkService.Solve3Batch), CSV or JSONL")
              : app.add_subcommand("batch",
                                   "Solve many targets for one limb "
                                   "(IkService.SolveBatch), CSV or JSONL");
  flags->command = batch;
  AddLimbFlags(batch, &flags->limb, /*defaults=*/false);
  batch->add_option("--in", flags->in, "Targets file, - for stdin")
      ->type_name("FILE|-")
      ->required();
  batch
      ->add_option("--out", flags->out,
                   "Results file (created or truncated), - for stdout")
      ->type_name("FILE|-")
      ->required();
  batch
      ->add_option("--format", flags->format,
                   "Format of both --in and --out (default csv)")
      ->type_name("csv|jsonl");
  batch
      ->add_option("--chunk-size", flags->chunk,
                   std::string("Targets per ") +
                       (spatial ? "Solve3Batch" : "SolveBatch") +
                       " call, >= 1, at most the server's --max-batch "
                       "(default 10000)")
      ->type_name("N");
  batch
      ->add_option("--answer-fields", flags->answer_fields,
                   spatial ? "Only these answer columns (besides x,y,z,"
                             "outcome): elbow, end, angles, miss_distance, "
                             "stretch_factor, soften_distance, outcome; "
                             "default all"
                           : "Only these answer columns (besides x,y,"
                             "outcome): angles, miss_distance, end, "
                             "stretch_factor, soften_distance, outcome; "
                             "default all")
      ->type_name("NAME,...");
  flags->reach_shaping_options =
      AddReachShapingFlags(batch, &flags->reach_shaping, "radians");
  AddConnectionFlags(batch, &flags->connection);
  batch->footer(spatial ? kBatch3Footer : kBatchFooter);
  CLI::Option* pole =
      batch
          ->add_option("--pole", flags->pole,
                       "The pole for every target (required): the elbow "
                       "bends towards it")
          ->type_name("X,Y,Z");
  if (spatial) {
    // Declared with the planar limb's flags, refused with a message naming
    // them (ParseBatch3Flags), so not offered in --help.
    batch->get_option("--bend")->group("");
    batch->get_option("--limits")->group("");
    AddElbowLimitsFlag(batch, &flags->reach_shaping,
                       &flags->reach_shaping_options);
  } else {
    // 0.1.0's spelling of ik batch3, kept for one release; not in --help.
    batch->add_flag("--3d", flags->spatial)->group("");
    pole->group("");
  }
  return {batch, [flags]() { return RunBatchFlags(*flags); }};
}

}  // namespace

Command AddBatchCommand(CLI::App& app) {
  return AddBatchSubcommand(app, /*spatial=*/false);
}

Command AddBatch3Command(CLI::App& app) {
  return AddBatchSubcommand(app, /*spatial=*/true);
}

}  // namespace ik::client::cli
