// `ik health`: the standard grpc.health.v1.Health/Check.
#ifndef IK_CLIENT_HEALTH_H_
#define IK_CLIENT_HEALTH_H_

#include <ostream>
#include <string>

#include "client/channel.h"
#include "client/command_result.h"

namespace ik::client {

inline constexpr char kDefaultHealthService[] = "ik.v1.IkService";

struct HealthCommandOptions {
  std::string service = kDefaultHealthService;  // "" = the whole server.
};

// Calls Health/Check for options.service and writes the status name (e.g.
// "SERVING") as one line to `out`. Returns Ok for SERVING; kNotServing when
// the server answers anything else (UNKNOWN, NOT_SERVING, or NOT_FOUND for a
// service it does not know, written as "SERVICE_UNKNOWN"); Failure with
// "Health.Check failed: CODE: message" when the call fails otherwise (e.g.
// UNAVAILABLE when the server cannot be reached).
CommandResult RunHealth(const ConnectionOptions& connection,
                        const HealthCommandOptions& options, std::ostream& out);

}  // namespace ik::client

#endif  // IK_CLIENT_HEALTH_H_
