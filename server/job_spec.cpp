// JobSpec checks and its JSON form.
#include "server/job_spec.h"

#include <nlohmann/json.hpp>

#include "core/ablation.h"
#include "core/brain.h"
#include "models/body_description.h"
#include "models/training.h"
#include "proto/error.h"

namespace flocke::server {

JobSpec job_spec_from_request(const proto::SubmitJob& request, const std::string& body,
                              long max_steps) {
  JobSpec spec;
  spec.body = body;
  body_description_by_name(spec.body);  // throws for an unknown body
  spec.scene = request.scene().empty() ? "flat" : request.scene();
  scene_from_name(spec.scene);  // throws naming the scenes
  spec.course = request.course().empty() ? "seeded" : request.course();
  course_from_name(spec.course);  // throws naming the courses
  if (request.steps() < 1 || request.steps() > max_steps) {
    throw Error(ErrorKind::kInvalidArgument, "a job runs 1 to " + std::to_string(max_steps) +
                                                 " steps, not " + std::to_string(request.steps()));
  }
  spec.steps = static_cast<long>(request.steps());
  spec.seed = request.seed() == 0 ? 1 : request.seed();
  BrainConfig probe;
  for (const auto& m : request.without()) {
    disable_mechanism(probe, m);  // throws naming the mechanisms
    spec.without.push_back(m);
  }
  return spec;
}

std::string job_spec_json(const JobSpec& spec) {
  nlohmann::ordered_json j;
  j["body"] = spec.body;
  j["scene"] = spec.scene;
  j["steps"] = spec.steps;
  j["seed"] = spec.seed;
  j["without"] = spec.without;
  j["course"] = spec.course;
  return j.dump();
}

JobSpec job_spec_from_json(const std::string& json) {
  try {
    const auto j = nlohmann::json::parse(json);
    JobSpec spec;
    spec.body = j.at("body").get<std::string>();
    spec.scene = j.at("scene").get<std::string>();
    spec.steps = j.at("steps").get<long>();
    spec.seed = j.at("seed").get<std::uint64_t>();
    spec.without = j.at("without").get<std::vector<std::string>>();
    spec.course = j.value("course", "seeded");  // specs stored before courses had none
    return spec;
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorKind::kCorrupt, std::string("a stored job spec does not read: ") + e.what());
  }
}

std::string job_robot_name(std::int64_t job) { return "job-" + std::to_string(job); }

}  // namespace flocke::server
