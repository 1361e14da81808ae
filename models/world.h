// A MuJoCo world: one body file and one scene file composed into one model (MuJoCo's
// <include> through an in-memory file system), with its mjModel and mjData.
#pragma once

#include <mujoco/mujoco.h>

#include <filesystem>
#include <memory>
#include <string>

#include "proto/error.h"

namespace flocke {

class World {
 public:
  // Composes `body_file` with `scene_file` (both MJCF with a <mujoco> root). Throws
  // Error naming the file for a missing file or MuJoCo's parse or compile error.
  static World load(const std::filesystem::path& body_file,
                    const std::filesystem::path& scene_file);

  mjModel* model() const { return model_.get(); }
  mjData* data() const { return data_.get(); }
  const std::filesystem::path& body_file() const { return body_file_; }
  const std::filesystem::path& scene_file() const { return scene_file_; }

  // Object id by name, or Error naming the body file and the missing object.
  int id_of(mjtObj type, const std::string& name, const char* what) const;

 private:
  struct ModelDeleter {
    void operator()(mjModel* m) const { mj_deleteModel(m); }
  };
  struct DataDeleter {
    void operator()(mjData* d) const { mj_deleteData(d); }
  };
  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
  std::filesystem::path body_file_, scene_file_;
};

// Where the shipped bodies/ and scenes/ live: $FLOCKE_MODELS if set, else the source tree's
// models/ folder this build was configured from.
std::filesystem::path models_directory();

}  // namespace flocke
