// World composition and loading.
#include "models/world.h"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace flocke {
namespace {

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::kNotFound, path.string() + ": cannot open model file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Owns an mjVFS for the duration of a load (it is large: keep it off the stack).
struct MemoryFiles {
  MemoryFiles() { mj_defaultVFS(&vfs); }
  ~MemoryFiles() { mj_deleteVFS(&vfs); }
  void add(const std::string& name, const std::string& text) {
    if (mj_makeEmptyFileVFS(&vfs, name.c_str(), static_cast<int>(text.size())) != 0) {
      throw Error(ErrorKind::kInvalidArgument,
                  name + ": cannot stage model file (duplicate name?)");
    }
    std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, name.c_str())], text.data(), text.size());
  }
  mjVFS vfs;
};

}  // namespace

World World::load(const std::filesystem::path& body_file, const std::filesystem::path& scene_file) {
  const std::string body_text = read_text(body_file);
  const std::string scene_text = read_text(scene_file);
  // Distinct in-memory names, so a body and a scene that share a file name still compose.
  const std::string body_name = "body-" + body_file.filename().string();
  const std::string scene_name = "scene-" + scene_file.filename().string();
  auto files = std::make_unique<MemoryFiles>();
  files->add(body_name, body_text);
  files->add(scene_name, scene_text);
  files->add("world.xml", "<mujoco model=\"" + body_file.stem().string() + "-" +
                              scene_file.stem().string() + "\"><include file=\"" + body_name +
                              "\"/><include file=\"" + scene_name + "\"/></mujoco>");
  char error[1024] = "";
  mjModel* model = mj_loadXML("world.xml", &files->vfs, error, sizeof(error));
  if (!model) {
    std::string message = error;
    for (char& c : message) {
      if (c == '\n') c = ' ';
    }
    throw Error(ErrorKind::kInvalidArgument,
                body_file.string() + " + " + scene_file.string() + ": " + message);
  }
  World world;
  world.model_.reset(model);
  world.data_.reset(mj_makeData(model));
  world.body_file_ = body_file;
  world.scene_file_ = scene_file;
  return world;
}

int World::id_of(mjtObj type, const std::string& name, const char* what) const {
  const int id = mj_name2id(model_.get(), type, name.c_str());
  if (id < 0)
    throw Error(ErrorKind::kInvalidArgument,
                body_file_.string() + ": no " + what + " named '" + name + "'");
  return id;
}

std::filesystem::path models_directory() {
  if (const char* override_dir = std::getenv("FLOCKE_MODELS")) return override_dir;
  return FLOCKE_MODELS_DIR;
}

}  // namespace flocke
