// The playground's static files (client/web/), compiled into ikd: CMake
// generates web_assets.cc from the files at build time
// (cmake/embed_files.cmake), so ikd needs no files at run time.
#ifndef IK_SERVER_WEB_ASSETS_H_
#define IK_SERVER_WEB_ASSETS_H_

#include <span>
#include <string_view>

namespace ik::server {

struct WebAsset {
  // URL path, e.g. "/index.html", "/playground.js".
  std::string_view path;
  // The file's bytes.
  std::string_view body;
};

// Every embedded file, in path order.
std::span<const WebAsset> WebAssets();

}  // namespace ik::server

#endif  // IK_SERVER_WEB_ASSETS_H_
