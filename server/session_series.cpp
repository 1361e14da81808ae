// The thinning: one pass over the frames, a page of them at a time.
#include "server/session_series.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "proto/error.h"

namespace flocke::server {
namespace {

struct ColumnReader {
  std::string name;
  std::function<float(const proto::Frame&)> read;
};

const std::vector<ColumnReader>& column_readers() {
  static const std::vector<ColumnReader> readers = [] {
    using F = proto::Frame;
    std::vector<ColumnReader> r = {
        {"competence", [](const F& f) { return f.competence(); }},
        {"cpg_weight", [](const F& f) { return f.cpg_weight(); }},
        {"actor_share", [](const F& f) { return f.actor_share(); }},
        {"dopamine", [](const F& f) { return f.dopamine(); }},
        {"norepinephrine", [](const F& f) { return f.norepinephrine(); }},
        {"firing_fraction", [](const F& f) { return f.firing_fraction(); }},
        {"reward", [](const F& f) { return f.reward(); }},
        {"mean_abs_correction", [](const F& f) { return f.mean_abs_correction(); }},
        {"forward_velocity_m_s", [](const F& f) { return f.forward_velocity_m_s(); }},
        {"forward_progress_m", [](const F& f) { return f.forward_progress_m(); }},
        {"roll_rad", [](const F& f) { return f.roll_rad(); }},
        {"pitch_rad", [](const F& f) { return f.pitch_rad(); }},
        {"yaw_rad", [](const F& f) { return f.yaw_rad(); }},
        {"gyro_x_rad_s", [](const F& f) { return f.gyro_x_rad_s(); }},
        {"gyro_y_rad_s", [](const F& f) { return f.gyro_y_rad_s(); }},
        {"gyro_z_rad_s", [](const F& f) { return f.gyro_z_rad_s(); }},
        {"upright", [](const F& f) { return f.upright(); }},
        {"fallen", [](const F& f) { return f.fallen() ? 1.0f : 0.0f; }},
        {"range_m", [](const F& f) { return f.range_m(); }},
        {"steer", [](const F& f) { return f.steer(); }},
        {"x_m", [](const F& f) { return f.x_m(); }},
        {"y_m", [](const F& f) { return f.y_m(); }},
        {"height_m", [](const F& f) { return f.height_m(); }},
        {"light_brightness", [](const F& f) { return f.light_brightness(); }},
        {"ball_distance_m", [](const F& f) { return f.ball_distance_m(); }},
        {"compute_us", [](const F& f) { return f.compute_us(); }},
    };
    constexpr int kJoints = 12;
    for (int i = 0; i < kJoints; ++i) {
      r.push_back({"joint_angle_rad[" + std::to_string(i) + "]", [i](const F& f) {
                     return i < f.joint_angle_rad_size() ? f.joint_angle_rad(i) : NAN;
                   }});
    }
    for (int i = 0; i < kJoints; ++i) {
      r.push_back({"command[" + std::to_string(i) + "]",
                   [i](const F& f) { return i < f.command_size() ? f.command(i) : NAN; }});
    }
    return r;
  }();
  return readers;
}

// NaN-aware: a NaN never wins against a number, so a bucket is NaN only when all are.
float lesser(float a, float b) { return std::isnan(a) || b < a ? b : a; }
float greater(float a, float b) { return std::isnan(a) || b > a ? b : a; }

// Frames read at once: about 8 MB decoded.
constexpr std::size_t kPageFrames = 20000;

}  // namespace

const std::vector<std::string>& series_column_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& c : column_readers()) out.push_back(c.name);
    return out;
  }();
  return names;
}

proto::Series read_series(storage::SessionLog& sessions, std::int64_t session,
                          std::uint64_t expected_frames, const proto::ReadSeries& request) {
  if (request.buckets() > kMaxSeriesBuckets) {
    throw Error(ErrorKind::kInvalidArgument,
                "a series has at most " + std::to_string(kMaxSeriesBuckets) + " buckets, not " +
                    std::to_string(request.buckets()));
  }
  const std::uint64_t buckets = request.buckets() == 0 ? kDefaultSeriesBuckets : request.buckets();
  std::vector<const ColumnReader*> chosen;
  for (const std::string& name : request.columns()) {
    const auto& all = column_readers();
    const auto it =
        std::find_if(all.begin(), all.end(), [&](const ColumnReader& c) { return c.name == name; });
    if (it == all.end()) {
      throw Error(ErrorKind::kInvalidArgument,
                  "a series has no column '" + name +
                      "' (try competence, cpg_weight, actor_share, x_m, command[0] ...)");
    }
    chosen.push_back(&*it);
  }
  if (chosen.empty())
    for (const auto& c : column_readers()) chosen.push_back(&c);

  proto::Series out;
  out.set_session_id(session);
  const std::uint64_t per_bucket =
      std::max<std::uint64_t>(1, (expected_frames + buckets - 1) / buckets);
  out.set_frames_per_bucket(per_bucket);
  const std::uint64_t used_buckets = (expected_frames + per_bucket - 1) / per_bucket;
  std::vector<proto::SeriesColumn*> columns;
  for (const ColumnReader* c : chosen) {
    proto::SeriesColumn* column = out.add_columns();
    column->set_name(c->name);
    column->mutable_min()->Reserve(static_cast<int>(used_buckets));
    column->mutable_max()->Reserve(static_cast<int>(used_buckets));
    column->mutable_first()->Reserve(static_cast<int>(used_buckets));
    columns.push_back(column);
  }

  std::uint64_t read = 0;
  const storage::SessionLog::BulkRead mapped(sessions);
  storage::FrameRange range;
  proto::FrameBatch page;
  while (read < expected_frames) {
    page.Clear();
    sessions.frames_into(session, range,
                         std::min<std::uint64_t>(kPageFrames, expected_frames - read), page);
    if (page.frames_size() == 0) break;
    for (const proto::Frame& frame : page.frames()) {
      const bool starts_bucket = read % per_bucket == 0;
      if (starts_bucket) {
        out.add_first_sequence(frame.sequence());
        out.add_time_s(frame.time_s());
      }
      for (std::size_t c = 0; c < columns.size(); ++c) {
        const float value = chosen[c]->read(frame);
        proto::SeriesColumn& column = *columns[c];
        if (starts_bucket) {
          column.add_min(value);
          column.add_max(value);
          column.add_first(value);
        } else {
          const int last = column.min_size() - 1;
          column.set_min(last, lesser(column.min(last), value));
          column.set_max(last, greater(column.max(last), value));
        }
      }
      ++read;
    }
    range.first_sequence = page.frames(page.frames_size() - 1).sequence() + 1;
  }
  out.set_frame_count(read);
  return out;
}

}  // namespace flocke::server
