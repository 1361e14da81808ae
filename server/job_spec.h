// What a training job runs, as the job queue keeps it (one JSON object): body, scene,
// course, steps, seed and the mechanisms switched off. Checked once, when it is submitted.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "proto/api.pb.h"

namespace flocke::server {

struct JobSpec {
  std::string body;
  std::string scene = "flat";
  long steps = 0;
  std::uint64_t seed = 1;
  std::vector<std::string> without;
  std::string course = "seeded";  // the light and wall scenes' (models/training.h)
};

// Error(kInvalidArgument) naming the bad field (an unknown scene or mechanism, steps out
// of 1..max_steps).
JobSpec job_spec_from_request(const proto::SubmitJob& request, const std::string& body,
                              long max_steps);
std::string job_spec_json(const JobSpec& spec);
JobSpec job_spec_from_json(const std::string& json);
// The robot name a job's sim session is recorded under ("job-12").
std::string job_robot_name(std::int64_t job);

}  // namespace flocke::server
