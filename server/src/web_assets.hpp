// The dashboard's files (server/web, bundled by esbuild), embedded at build time.
#pragma once

#include <span>
#include <string_view>

namespace tipcast::server {

struct WebAsset {
  std::string_view path;          ///< URL path, "/" for the page
  std::string_view content_type;
  std::string_view body;
};

/// Every embedded file; when the bundle could not be built, a page saying so.
std::span<const WebAsset> web_assets();

}  // namespace tipcast::server
