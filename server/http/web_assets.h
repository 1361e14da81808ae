// The dashboard's files, compiled into the binary (server/web/ and Debian's Chart.js, by
// embed_web_assets.cmake at build time): nothing to install beside flocke-server and
// nothing fetched at run time.
#pragma once

#include <string_view>

namespace flocke::server {

struct WebAsset {
  std::string_view path;          // "/assets/app.js"; index.html is "/"
  std::string_view content_type;  // "text/javascript; charset=utf-8"
  std::string_view bytes;
};

// nullptr when there is no such file.
const WebAsset* find_web_asset(std::string_view path);

}  // namespace flocke::server
